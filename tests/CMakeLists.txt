find_package(GTest REQUIRED)
include(GoogleTest)

# Model tests: no GL, run anywhere.
file(GLOB_RECURSE N3DMM_MODEL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/model/*.cpp)
add_executable(n3dmm_model_tests ${N3DMM_MODEL_TEST_SOURCES})
target_link_libraries(n3dmm_model_tests PRIVATE n3dmm::model GTest::gtest GTest::gtest_main n3dmm_warnings)
target_compile_definitions(n3dmm_model_tests PRIVATE
  N3DMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  N3DMM_ASSIMP_MODELS_DIR="/usr/share/assimp/models")
gtest_discover_tests(n3dmm_model_tests DISCOVERY_TIMEOUT 60)

# CLI tests run the built n3dmm binary end to end.
file(GLOB_RECURSE N3DMM_APP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
if(N3DMM_APP_TEST_SOURCES)
  add_executable(n3dmm_app_tests ${N3DMM_APP_TEST_SOURCES})
  target_link_libraries(n3dmm_app_tests PRIVATE n3dmm::model GTest::gtest GTest::gtest_main n3dmm_warnings)
  target_compile_definitions(n3dmm_app_tests PRIVATE N3DMM_CLI="$<TARGET_FILE:n3dmm>")
  add_dependencies(n3dmm_app_tests n3dmm)
  gtest_discover_tests(n3dmm_app_tests DISCOVERY_TIMEOUT 60)
endif()

# GL tests (*GLTest) render offscreen; CTest runs them under Xvfb (see scripts/test.sh).
file(GLOB_RECURSE N3DMM_GL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/renderer/*.cpp)
if(N3DMM_BUILD_GUI AND N3DMM_GL_TEST_SOURCES)
  add_executable(n3dmm_gl_tests ${N3DMM_GL_TEST_SOURCES})
  target_link_libraries(n3dmm_gl_tests PRIVATE n3dmm::renderer n3dmm::model GTest::gtest GTest::gtest_main
    n3dmm_warnings)
  target_compile_definitions(n3dmm_gl_tests PRIVATE N3DMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(n3dmm_gl_tests DISCOVERY_TIMEOUT 60)
endif()
