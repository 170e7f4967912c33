#pragma once
// NumPy .npy arrays (format versions 1.0, 2.0, 3.0) of float32 or float64, little-endian, C order.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

namespace n3dmm {

struct NpyArray {
  std::vector<size_t> shape;
  std::vector<float> values;  // row-major; float64 files are converted to float32
};

// Reads an array. Throws std::runtime_error naming the file and the problem for: a missing file, a
// bad magic string, an unknown version, a malformed header dictionary, a dtype other than <f4/<f8
// (big-endian '>f4' is refused by name), fortran_order True, a data section shorter or longer than
// the shape implies, and sizes that overflow.
// progress, when given, hears the bytes of data read so far, every few MB and at the end; it may throw to
// stop the read (the exception passes through).
using NpyReadProgress = std::function<void(uint64_t bytesRead, uint64_t bytesTotal)>;
NpyArray readNpy(const std::filesystem::path& path, const NpyReadProgress& progress = {});

// Writes float32 data of the given shape as a version 1.0 .npy (2.0 only if the header outgrows 64 KiB,
// as NumPy does), with the data 64-byte aligned, atomically. values may be null when the shape is empty.
void writeNpy(const std::filesystem::path& path, const std::vector<size_t>& shape, const float* values);

}  // namespace n3dmm
