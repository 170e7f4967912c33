// The .npy reader on arbitrary bytes, through its public entry point (a file: the reader streams large
// arrays rather than holding them twice). The file lives in /dev/shm when there is one.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "model/data/npy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path path =
      (std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path()) /
      ("n3dmm-npy-fuzz-" + std::to_string(::getpid()) + ".npy");
  {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const n3dmm::NpyArray array = n3dmm::readNpy(path);
    (void)array;
  } catch (const std::exception&) {
  }
  return 0;
}
