#pragma once
// Compressed sparse rows: the form of the hierarchy's down- and up-sampling operators.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace n3dmm {

struct SparseMatrix {
  size_t rows = 0;
  size_t cols = 0;
  std::vector<int32_t> rowStart;  // rows + 1 offsets into columns/values
  std::vector<int32_t> columns;
  std::vector<float> values;

  size_t nonZeroCount() const { return columns.size(); }

  // out (rows x width) = this (rows x cols) * in (cols x width), both row-major.
  void multiply(const float* in, size_t width, float* out) const {
    for (size_t r = 0; r < rows; ++r) {
      float* target = out + r * width;
      for (size_t c = 0; c < width; ++c) target[c] = 0.0f;
      for (int32_t k = rowStart[r]; k < rowStart[r + 1]; ++k) {
        const float* source = in + static_cast<size_t>(columns[k]) * width;
        const float weight = values[k];
        for (size_t c = 0; c < width; ++c) target[c] += weight * source[c];
      }
    }
  }
};

}  // namespace n3dmm
