// The OBJ, PLY and OFF readers on arbitrary bytes: the first byte picks the format, the rest is the file.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "model/geometry/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* const kExtensions[] = {".obj", ".ply", ".off"};
  static const std::filesystem::path folder =
      std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path();
  const std::filesystem::path path =
      folder / ("n3dmm-mesh-fuzz-" + std::to_string(::getpid()) + kExtensions[data[0] % 3]);
  {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    const n3dmm::Mesh mesh = n3dmm::readMesh(path);
    (void)mesh;
  } catch (const std::exception&) {
  }
  return 0;
}
