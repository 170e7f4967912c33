#pragma once
// PNG output for pictures made anywhere in the project (offscreen renders, plots).
#include <cstdint>
#include <filesystem>

namespace n3dmm {

// Writes width x height pixels of `channels` (3: RGB, 4: RGBA) 8-bit values, rows top to bottom,
// atomically (temporary file, then rename). Throws std::runtime_error naming the path on failure.
void writePng(const std::filesystem::path& path, int width, int height, int channels, const uint8_t* pixels);

}  // namespace n3dmm
