#include "renderer/image.h"

#include <algorithm>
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

void savePng(const std::filesystem::path& path, const Image& image) {
  const size_t expected =
      4 * static_cast<size_t>(std::max(image.width, 0)) * static_cast<size_t>(std::max(image.height, 0));
  if (image.width <= 0 || image.height <= 0 || image.pixels.size() != expected) {
    throw std::runtime_error(
        path.string() + ": cannot write PNG: expected a non-empty image of width * height * " +
        "4 bytes, got " + std::to_string(image.width) + " x " + std::to_string(image.height) + " with " +
        std::to_string(image.pixels.size()) + " bytes");
  }
  writeFileAtomically(path, [&](std::ostream& stream) {
    if (stbi_write_png_to_func(writeToStream, &stream, image.width, image.height, 4, image.pixels.data(),
                               4 * image.width) == 0) {
      throw std::runtime_error(path.string() + ": PNG encoding failed");
    }
  });
}

}  // namespace n3dmm
