# n3dmm::ui: the explorer's parts (their state, the operations on it) and their Dear ImGui panels. No gl* calls: the
# renderer uploads what the panels change. Debian's libimgui-dev ships imgui and its backends as one
# static library; only the panels' ImGui calls are used here.

find_package(glm REQUIRED)
file(GLOB N3DMM_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(n3dmm_ui STATIC ${N3DMM_UI_SOURCES})
add_library(n3dmm::ui ALIAS n3dmm_ui)
add_dependencies(n3dmm_ui n3dmm_layer_check)
target_include_directories(n3dmm_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(n3dmm_ui SYSTEM PUBLIC /usr/include/imgui)
target_link_libraries(n3dmm_ui PUBLIC n3dmm::model PkgConfig::IMGUI glm::glm PRIVATE n3dmm_warnings)
target_compile_definitions(n3dmm_ui PRIVATE N3DMM_VERSION="${PROJECT_VERSION}")  # Help > About
