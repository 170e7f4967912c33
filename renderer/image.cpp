#include "renderer/image.h"

#include <algorithm>
#include <ostream>
#include <stdexcept>
#include <string>

#include "model/io/png_file.h"

namespace n3dmm {

void savePng(const std::filesystem::path& path, const Image& image) {
  const size_t expected =
      4 * static_cast<size_t>(std::max(image.width, 0)) * static_cast<size_t>(std::max(image.height, 0));
  if (image.width <= 0 || image.height <= 0 || image.pixels.size() != expected) {
    throw std::runtime_error(
        path.string() + ": cannot write PNG: expected a non-empty image of width * height * " +
        "4 bytes, got " + std::to_string(image.width) + " x " + std::to_string(image.height) + " with " +
        std::to_string(image.pixels.size()) + " bytes");
  }
  writePng(path, image.width, image.height, 4, image.pixels.data());
}

}  // namespace n3dmm
