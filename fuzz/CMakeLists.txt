# libFuzzer targets for every loader of outside files (scripts/fuzz.sh builds and runs them; docs/hardening.md).
foreach(target checkpoint npy mesh)
  add_executable(${target}_fuzzer ${CMAKE_CURRENT_SOURCE_DIR}/${target}_fuzzer.cpp)
  target_link_libraries(${target}_fuzzer PRIVATE n3dmm::model)
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()
