#pragma once
// An RGBA8 picture in memory (what offscreen renders produce) and PNG output.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace n3dmm {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;  // width * height * 4 bytes, RGBA, row-major, top row first

  // The four bytes of pixel (x, y), y counted from the top; the caller keeps x, y inside the image.
  const uint8_t* pixel(int x, int y) const {
    return pixels.data() + 4 * (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x));
  }
};

// Writes the image as an 8-bit RGBA PNG, atomically (temporary file then rename). Throws
// std::runtime_error naming the path when the image is empty or inconsistent or the write fails.
void savePng(const std::filesystem::path& path, const Image& image);

}  // namespace n3dmm
