#include "model/io/png_file.h"

#include <ostream>
#include <stdexcept>
#include <string>

#include "model/core/atomic_file.h"

// The one translation unit implementing stb_image_write; static keeps its symbols private to it.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb_image_write.h>

namespace n3dmm {
namespace {

void writeToStream(void* context, void* data, int size) {
  static_cast<std::ostream*>(context)->write(static_cast<const char*>(data), size);
}

}  // namespace

void writePng(const std::filesystem::path& path, int width, int height, int channels, const uint8_t* pixels) {
  if (width <= 0 || height <= 0 || (channels != 3 && channels != 4) || pixels == nullptr) {
    throw std::runtime_error(path.string() + ": cannot write PNG of " + std::to_string(width) + " x " +
                             std::to_string(height) + " pixels with " + std::to_string(channels) + " channels");
  }
  writeFileAtomically(path, [&](std::ostream& stream) {
    if (stbi_write_png_to_func(writeToStream, &stream, width, height, channels, pixels, channels * width) == 0) {
      throw std::runtime_error(path.string() + ": PNG encoding failed");
    }
  });
}

}  // namespace n3dmm
