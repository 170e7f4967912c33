#include "model/metrics/reconstruction_error.h"

#include <algorithm>
#include <cmath>

namespace n3dmm {

ReconstructionErrors reconstructionErrors(const float* truth, const float* reconstruction, size_t count,
                                          size_t vertexCount) {
  ReconstructionErrors errors;
  errors.perSample.assign(count, 0.0f);
  errors.perVertexMean.assign(vertexCount, 0.0f);
  const size_t total = count * vertexCount;
  if (total == 0) return errors;
  std::vector<float> distances(total);
  std::vector<double> vertexSums(vertexCount, 0.0);
  double sum = 0, sumSquares = 0;
  for (size_t m = 0; m < count; ++m) {
    double sampleSum = 0;
    for (size_t v = 0; v < vertexCount; ++v) {
      const size_t i = m * vertexCount + v;
      const double dx = static_cast<double>(truth[3 * i]) - reconstruction[3 * i];
      const double dy = static_cast<double>(truth[3 * i + 1]) - reconstruction[3 * i + 1];
      const double dz = static_cast<double>(truth[3 * i + 2]) - reconstruction[3 * i + 2];
      const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      distances[i] = static_cast<float>(d);
      sampleSum += d;
      vertexSums[v] += d;
      sum += d;
      sumSquares += d * d;
    }
    errors.perSample[m] = static_cast<float>(sampleSum / static_cast<double>(vertexCount));
  }
  for (size_t v = 0; v < vertexCount; ++v) errors.perVertexMean[v] = static_cast<float>(vertexSums[v] / static_cast<double>(count));
  errors.mean = sum / static_cast<double>(total);
  errors.std = std::sqrt(std::max(0.0, sumSquares / static_cast<double>(total) - errors.mean * errors.mean));
  const size_t middle = total / 2;
  std::nth_element(distances.begin(), distances.begin() + static_cast<std::ptrdiff_t>(middle), distances.end());
  double median = distances[middle];
  if (total % 2 == 0) {
    median = 0.5 * (median + *std::max_element(distances.begin(), distances.begin() + static_cast<std::ptrdiff_t>(middle)));
  }
  errors.median = median;
  return errors;
}

}  // namespace n3dmm
