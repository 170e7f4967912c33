# n3dmm::renderer: OpenGL 3.3 core drawing (GPU meshes, shaders, camera, offscreen targets). The only
# library that calls gl*; the explorer window and n3dmm-render build on it.
find_package(glfw3 3.3 REQUIRED)
find_package(glm REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

file(GLOB N3DMM_RENDERER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(n3dmm_renderer STATIC ${N3DMM_RENDERER_SOURCES})
add_library(n3dmm::renderer ALIAS n3dmm_renderer)
add_dependencies(n3dmm_renderer n3dmm_layer_check)
target_include_directories(n3dmm_renderer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(n3dmm_renderer
  PUBLIC n3dmm::model glm::glm PkgConfig::EPOXY PkgConfig::IMGUI ${CMAKE_DL_LIBS}
  PRIVATE glfw n3dmm_warnings)
# ImGui's headers are not ours to keep warning-free.
target_include_directories(n3dmm_renderer SYSTEM PUBLIC /usr/include/imgui)
