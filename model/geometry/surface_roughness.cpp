#include "model/geometry/surface_roughness.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace n3dmm {

SurfaceRoughness::SurfaceRoughness(const Mesh& topology) {
  const size_t v = topology.vertexCount();
  std::vector<std::vector<int32_t>> rings(v);
  for (const Triangle& triangle : topology.triangles) {
    for (int corner = 0; corner < 3; ++corner) {
      const int32_t a = triangle[corner];
      if (a < 0 || static_cast<size_t>(a) >= v) {
        throw std::invalid_argument("SurfaceRoughness: a triangle names vertex " + std::to_string(a) + " of " +
                                    std::to_string(v));
      }
      rings[a].push_back(triangle[(corner + 1) % 3]);
      rings[a].push_back(triangle[(corner + 2) % 3]);
    }
  }
  offsets_.assign(v + 1, 0);
  for (size_t i = 0; i < v; ++i) {
    std::sort(rings[i].begin(), rings[i].end());
    rings[i].erase(std::unique(rings[i].begin(), rings[i].end()), rings[i].end());
    neighbours_.insert(neighbours_.end(), rings[i].begin(), rings[i].end());
    offsets_[i + 1] = static_cast<int64_t>(neighbours_.size());
    if (!rings[i].empty()) ++connectedVertices_;
  }
}

double SurfaceRoughness::of(const float* positions) const {
  if (connectedVertices_ == 0) return 0;
  double sum = 0;
  for (size_t i = 0; i + 1 < offsets_.size(); ++i) {
    const int64_t begin = offsets_[i], end = offsets_[i + 1];
    if (begin == end) continue;
    double mean[3] = {0, 0, 0};
    for (int64_t k = begin; k < end; ++k) {
      const float* q = positions + 3 * static_cast<size_t>(neighbours_[static_cast<size_t>(k)]);
      for (int c = 0; c < 3; ++c) mean[c] += q[c];
    }
    const double inverse = 1.0 / static_cast<double>(end - begin);
    const float* p = positions + 3 * i;
    const double dx = p[0] - mean[0] * inverse, dy = p[1] - mean[1] * inverse, dz = p[2] - mean[2] * inverse;
    sum += std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  return sum / static_cast<double>(connectedVertices_);
}

double SurfaceRoughness::meanOf(const float* positions, size_t count) const {
  if (count == 0) return 0;
  double sum = 0;
  for (size_t m = 0; m < count; ++m) sum += of(positions + m * vertexCount() * 3);
  return sum / static_cast<double>(count);
}

}  // namespace n3dmm
