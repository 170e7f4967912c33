#pragma once
// Which vertex of a mesh lies under the mouse: the nearest triangle a ray hits, and its nearest corner.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "model/geometry/mesh.h"

namespace n3dmm {

struct RayHit {
  int32_t triangle = -1;
  int32_t vertex = -1;  // the hit triangle's corner nearest the hit point
  float distance = 0;   // along the ray, in units of its (normalised) direction
};

// Nearest intersection of the ray (origin, direction; normalised here) with the triangles, both faces
// counting; nullopt when it misses. positions: vertexCount * 3. Brute force Moller-Trumbore: about
// 0.1 ms for 10k triangles. Throws std::runtime_error for a zero or non-finite direction or a corner index
// outside the vertices.
std::optional<RayHit> pickVertex(const float* positions, size_t vertexCount,
                                 const std::vector<Triangle>& triangles, const std::array<float, 3>& origin,
                                 const std::array<float, 3>& direction);

}  // namespace n3dmm
