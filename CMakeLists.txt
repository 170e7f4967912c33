cmake_minimum_required(VERSION 3.22)
project(n3dmm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(N3DMM_WERROR "Treat warnings in project code as errors" OFF)
option(N3DMM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(N3DMM_BUILD_GUI "Build the renderer, UI and explorer (needs GLFW and OpenGL)" ON)
option(N3DMM_SANITIZE_THREAD "Instrument our code with ThreadSanitizer (docs/background-training.md)" OFF)
if(N3DMM_SANITIZE_THREAD)
  # Everything built here, tests included. LibTorch and libgomp stay uninstrumented, so TSan cannot see
  # OpenMP's barriers: run instrumented tests with one torch thread (docs/background-training.md).
  add_compile_options(-fsanitize=thread)
  add_link_options(-fsanitize=thread)
endif()

option(N3DMM_SANITIZE_ADDRESS "Instrument our code with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/asan-tests.sh)" OFF)
if(N3DMM_SANITIZE_ADDRESS)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
option(N3DMM_FUZZ "Build the libFuzzer targets of fuzz/ (clang; our code instrumented with ASan and UBSan)" OFF)
if(N3DMM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "N3DMM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings apply to our targets only; system headers (LibTorch, ImGui) are included as SYSTEM.
add_library(n3dmm_warnings INTERFACE)
target_compile_options(n3dmm_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion-null
  -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual)
if(N3DMM_WERROR)
  target_compile_options(n3dmm_warnings INTERFACE -Werror)
endif()

find_package(Threads REQUIRED)
# Imported targets are directory-scoped: find LibTorch here so that every folder sees them.
find_package(Torch REQUIRED)
# ATen's parallel_for is a header template: without OpenMP in our own code it runs on one thread.
find_package(OpenMP REQUIRED)

# The folders' order (cmake/layers.cmake): before anything compiles, every include is checked against it.
include(cmake/layers.cmake)
set(N3DMM_LAYERED_SOURCES)
foreach(layer IN LISTS N3DMM_LAYERS)
  file(GLOB_RECURSE layerSources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${layer}/*.h ${PROJECT_SOURCE_DIR}/${layer}/*.cpp)
  list(APPEND N3DMM_LAYERED_SOURCES ${layerSources})
endforeach()
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/layer_check.stamp
  COMMAND ${CMAKE_COMMAND} -DN3DMM_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DN3DMM_STAMP=${PROJECT_BINARY_DIR}/layer_check.stamp
    -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  DEPENDS ${N3DMM_LAYERED_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/layers.cmake ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "Checking every include against the layers of cmake/layers.cmake")
add_custom_target(n3dmm_layer_check DEPENDS ${PROJECT_BINARY_DIR}/layer_check.stamp)

add_subdirectory(model)
if(N3DMM_BUILD_GUI)
  # Debian's libimgui-dev: imgui and its GLFW/OpenGL3 backends in one static library (renderer and ui).
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET GLOBAL imgui)
  add_subdirectory(renderer)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
add_subdirectory(packaging)

if(N3DMM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(N3DMM_FUZZ)
  add_subdirectory(fuzz)
endif()
