find_package(GTest REQUIRED)
include(GoogleTest)

# Export tests read OBJ and PLY back with OpenMesh and run the Khronos glTF-Validator (node with the pinned
# npm package in tools/gltf-validator, installed by scripts/install-deps.sh). Without node the tests fail
# with that hint rather than skip.
find_package(OpenMesh REQUIRED)
find_program(N3DMM_NODE_EXECUTABLE node)
if(NOT N3DMM_NODE_EXECUTABLE)
  set(N3DMM_NODE_EXECUTABLE "")
endif()
set(N3DMM_EXPORT_TEST_DEFINITIONS
  N3DMM_NODE="${N3DMM_NODE_EXECUTABLE}"
  N3DMM_GLTF_VALIDATOR_DIR="${PROJECT_SOURCE_DIR}/tools/gltf-validator")

# Model tests: no GL, run anywhere.
file(GLOB_RECURSE N3DMM_MODEL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/model/*.cpp)
add_executable(n3dmm_model_tests ${N3DMM_MODEL_TEST_SOURCES})
target_link_libraries(n3dmm_model_tests PRIVATE n3dmm::model OpenMeshCore GTest::gtest GTest::gtest_main
  n3dmm_warnings)
target_compile_definitions(n3dmm_model_tests PRIVATE
  N3DMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  N3DMM_ASSIMP_MODELS_DIR="/usr/share/assimp/models"
  ${N3DMM_EXPORT_TEST_DEFINITIONS})
gtest_discover_tests(n3dmm_model_tests DISCOVERY_TIMEOUT 60)

# Crash safety: a writer process killed with SIGKILL mid-save, again and again (tests/crash).
add_executable(n3dmm_crash_writer ${CMAKE_CURRENT_SOURCE_DIR}/crash/crash_writer.cpp)
target_link_libraries(n3dmm_crash_writer PRIVATE n3dmm::model n3dmm_warnings)
add_executable(n3dmm_crash_tests ${CMAKE_CURRENT_SOURCE_DIR}/crash/crash_safety_test.cpp)
target_link_libraries(n3dmm_crash_tests PRIVATE n3dmm::model GTest::gtest GTest::gtest_main n3dmm_warnings)
target_compile_definitions(n3dmm_crash_tests PRIVATE N3DMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  N3DMM_CRASH_WRITER="$<TARGET_FILE:n3dmm_crash_writer>")
add_dependencies(n3dmm_crash_tests n3dmm_crash_writer)
gtest_discover_tests(n3dmm_crash_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# CLI tests run the built n3dmm binary end to end.
file(GLOB_RECURSE N3DMM_APP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
if(N3DMM_APP_TEST_SOURCES)
  add_executable(n3dmm_app_tests ${N3DMM_APP_TEST_SOURCES})
  target_link_libraries(n3dmm_app_tests PRIVATE n3dmm::model GTest::gtest GTest::gtest_main n3dmm_warnings)
  target_compile_definitions(n3dmm_app_tests PRIVATE N3DMM_CLI="$<TARGET_FILE:n3dmm>"
    N3DMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ${N3DMM_EXPORT_TEST_DEFINITIONS})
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

# The explorer: its state and panels without a window (n3dmm_ui_tests), and the real window driven by
# injected input, rendered offscreen under Xvfb (n3dmm_explorer_tests, *GLTest). Settings and training
# runs go to scratch directories, never the user's.
if(N3DMM_BUILD_GUI AND TARGET n3dmm_explorer_app)
  file(GLOB_RECURSE N3DMM_UI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ui/*.cpp)
  add_executable(n3dmm_ui_tests ${N3DMM_UI_TEST_SOURCES})
  target_link_libraries(n3dmm_ui_tests PRIVATE n3dmm::ui GTest::gtest GTest::gtest_main n3dmm_warnings)
  target_compile_definitions(n3dmm_ui_tests PRIVATE N3DMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(n3dmm_ui_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "N3DMM_CONFIG_DIR=${CMAKE_BINARY_DIR}/test-config;N3DMM_RUNS_DIR=${CMAKE_BINARY_DIR}/test-runs")

  file(GLOB_RECURSE N3DMM_EXPLORER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/explorer/*.cpp)
  add_executable(n3dmm_explorer_tests ${N3DMM_EXPLORER_TEST_SOURCES})
  target_link_libraries(n3dmm_explorer_tests PRIVATE n3dmm_explorer_app GTest::gtest GTest::gtest_main
    n3dmm_warnings)
  target_compile_definitions(n3dmm_explorer_tests PRIVATE N3DMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    N3DMM_EXPLORER="$<TARGET_FILE:n3dmm-explorer>" ${N3DMM_EXPORT_TEST_DEFINITIONS})
  add_dependencies(n3dmm_explorer_tests n3dmm-explorer)
  gtest_discover_tests(n3dmm_explorer_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "N3DMM_CONFIG_DIR=${CMAKE_BINARY_DIR}/test-config;N3DMM_RUNS_DIR=${CMAKE_BINARY_DIR}/test-runs")
endif()

# The .deb built, unpacked into a scratch root, and its programs run from there (packaging/README.md).
if(N3DMM_BUILD_GUI AND TARGET n3dmm-explorer)
  add_test(NAME PackageInstallTest
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/packaging/package_test.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(PackageInstallTest PROPERTIES TIMEOUT 600)
endif()

# A results folder of the reference PyTorch code, built by Python (Debian's python3-torch) to the reference's
# formats and layer semantics, converted by `n3dmm import-neural3dmm` and decoded by both.
add_test(NAME Neural3dmmImportTest
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/neural3dmm_import_test.py $<TARGET_FILE:n3dmm>
    ${PROJECT_SOURCE_DIR})
set_tests_properties(Neural3dmmImportTest PROPERTIES TIMEOUT 600)

# Results folders from someone else: crafted pickles and checkpoints that try to run a command (nothing runs,
# the file and class are named), malformed files (one line naming the file), the reference's layout and --run.
add_test(NAME Neural3dmmUntrustedFilesTest
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/neural3dmm_untrusted_files_test.py $<TARGET_FILE:n3dmm>
    ${PROJECT_SOURCE_DIR})
set_tests_properties(Neural3dmmUntrustedFilesTest PROPERTIES TIMEOUT 600)

# The include check of cmake/check_layers.cmake: the sources follow the layers, and a tree that does not
# (tests/layers/against_the_order) fails with each include against the order named, and only those.
add_test(NAME LayerCheck.TheSourcesFollowTheLayers
  COMMAND ${CMAKE_COMMAND} -DN3DMM_SOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
add_test(NAME LayerCheck.IncludesAgainstTheOrderAreNamed
  COMMAND ${CMAKE_COMMAND} -DN3DMM_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/layers/against_the_order
    -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(LayerCheck.IncludesAgainstTheOrderAreNamed PROPERTIES
  PASS_REGULAR_EXPRESSION "model/core/clock.h includes model/training/trainer.h: model/core builds on no other layer.*model/nn/layer.h includes imgui.h: model/ never includes GL, windowing or ImGui.*ui/panel.h includes app/cli/command.h: ui builds only on model/core"
  FAIL_REGULAR_EXPRESSION "includes model/core/clock.h|includes model/nn/layer.h")

# Function lengths (cmake/check_function_lengths.cmake, universal-ctags): no function of model/, ui/ or app/
# grows past 80 lines beyond those cmake/long_functions.txt still lists, and the check names a fixture's
# long function and a listed function that is no longer long.
find_program(N3DMM_CTAGS ctags)
if(NOT N3DMM_CTAGS)
  set(N3DMM_CTAGS "")
endif()
add_test(NAME FunctionLength.NoFunctionGrowsPastEightyLines
  COMMAND ${CMAKE_COMMAND} -DN3DMM_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DN3DMM_CTAGS=${N3DMM_CTAGS}
    -P ${PROJECT_SOURCE_DIR}/cmake/check_function_lengths.cmake)
add_test(NAME FunctionLength.TheCheckNamesLongAndNoLongerLongFunctions
  COMMAND ${CMAKE_COMMAND} -DN3DMM_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/function_lengths
    -DN3DMM_CTAGS=${N3DMM_CTAGS} -DN3DMM_LONG_FUNCTIONS=${CMAKE_CURRENT_SOURCE_DIR}/function_lengths/long_functions.txt
    -P ${PROJECT_SOURCE_DIR}/cmake/check_function_lengths.cmake)
set_tests_properties(FunctionLength.TheCheckNamesLongAndNoLongerLongFunctions PROPERTIES
  PASS_REGULAR_EXPRESSION "model/core/lengths.cpp:2: tooLong has 89 lines \\(at most 80\\).*model/core/lengths.cpp listedButShort: listed but no longer over 80 lines")
