# Thin executables over the libraries.
file(GLOB N3DMM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(n3dmm ${N3DMM_CLI_SOURCES})
add_dependencies(n3dmm n3dmm_layer_check)
target_link_libraries(n3dmm PRIVATE n3dmm::model n3dmm_warnings)
target_compile_definitions(n3dmm PRIVATE N3DMM_VERSION="${PROJECT_VERSION}" N3DMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(N3DMM_BUILD_GUI AND TARGET n3dmm_renderer)
  add_executable(n3dmm-render ${CMAKE_CURRENT_SOURCE_DIR}/render_main.cpp)
  target_link_libraries(n3dmm-render PRIVATE n3dmm::renderer n3dmm::model n3dmm_warnings)
endif()

# The explorer: its frame loop is a library so that the GL tests drive the real window and panels.
if(N3DMM_BUILD_GUI AND TARGET n3dmm_ui)
  add_library(n3dmm_explorer_app STATIC
    ${CMAKE_CURRENT_SOURCE_DIR}/explorer/explorer_app.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/explorer/explorer_options.cpp)
  target_link_libraries(n3dmm_explorer_app PUBLIC n3dmm::ui n3dmm::renderer n3dmm::model PRIVATE n3dmm_warnings)
  target_compile_definitions(n3dmm_explorer_app PRIVATE N3DMM_RESOURCE_DIR="${PROJECT_SOURCE_DIR}/resources")
  add_executable(n3dmm-explorer ${CMAKE_CURRENT_SOURCE_DIR}/explorer/main.cpp)
  target_link_libraries(n3dmm-explorer PRIVATE n3dmm_explorer_app n3dmm_warnings)
  target_compile_definitions(n3dmm-explorer PRIVATE N3DMM_VERSION="${PROJECT_VERSION}")
endif()
