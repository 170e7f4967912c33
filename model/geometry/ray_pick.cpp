#include "model/geometry/ray_pick.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace n3dmm {
namespace {

using Vec3 = std::array<double, 3>;

Vec3 vertexAt(const float* positions, int32_t vertex) {
  const float* p = positions + static_cast<size_t>(vertex) * 3;
  return {p[0], p[1], p[2]};
}
Vec3 minus(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

}  // namespace

std::optional<RayHit> pickVertex(const float* positions, size_t vertexCount,
                                 const std::vector<Triangle>& triangles, const std::array<float, 3>& origin,
                                 const std::array<float, 3>& direction) {
  const double length = std::sqrt(static_cast<double>(direction[0]) * direction[0] +
                                  static_cast<double>(direction[1]) * direction[1] +
                                  static_cast<double>(direction[2]) * direction[2]);
  if (!(length > 0) || !std::isfinite(length))
    throw std::runtime_error("pickVertex: the ray's direction has length " + std::to_string(length) +
                             ", expected a finite value > 0");
  const Vec3 start{origin[0], origin[1], origin[2]};
  const Vec3 ray{direction[0] / length, direction[1] / length, direction[2] / length};
  const auto bound = static_cast<int64_t>(vertexCount);

  std::optional<RayHit> nearest;
  double nearestDistance = std::numeric_limits<double>::infinity();
  for (size_t t = 0; t < triangles.size(); ++t) {
    const Triangle& triangle = triangles[t];
    for (size_t k = 0; k < 3; ++k) {
      if (triangle[k] < 0 || triangle[k] >= bound)
        throw std::runtime_error("pickVertex: triangle " + std::to_string(t) + " corner " +
                                 std::to_string(k) + " is " + std::to_string(triangle[k]) +
                                 ", expected 0 to " + std::to_string(bound - 1));
    }
    // Moller-Trumbore: solve origin + s ray = a + u (b - a) + v (c - a) by Cramer's rule.
    const Vec3 a = vertexAt(positions, triangle[0]);
    const Vec3 edge1 = minus(vertexAt(positions, triangle[1]), a);
    const Vec3 edge2 = minus(vertexAt(positions, triangle[2]), a);
    const Vec3 p = cross(ray, edge2);
    const double determinant = dot(edge1, p);
    // Zero for a ray in the triangle's plane or a degenerate triangle: no single hit point. Both signs are
    // kept, so back faces count.
    if (determinant == 0 || !std::isfinite(determinant)) continue;
    const double inverse = 1.0 / determinant;
    const Vec3 fromA = minus(start, a);
    const double u = dot(fromA, p) * inverse;
    if (u < 0 || u > 1) continue;
    const Vec3 q = cross(fromA, edge1);
    const double v = dot(ray, q) * inverse;
    if (v < 0 || u + v > 1) continue;
    const double distance = dot(edge2, q) * inverse;
    if (distance < 0 || distance >= nearestDistance) continue;
    nearestDistance = distance;
    // The nearest corner in space, which the largest barycentric weight only approximates on skinny
    // triangles.
    const Vec3 hit{start[0] + distance * ray[0], start[1] + distance * ray[1], start[2] + distance * ray[2]};
    int32_t corner = triangle[0];
    double cornerDistance = std::numeric_limits<double>::infinity();
    for (int32_t vertex : triangle) {
      const Vec3 offset = minus(vertexAt(positions, vertex), hit);
      const double squared = dot(offset, offset);
      if (squared < cornerDistance) {
        cornerDistance = squared;
        corner = vertex;
      }
    }
    nearest = RayHit{static_cast<int32_t>(t), corner, static_cast<float>(distance)};
  }
  return nearest;
}

}  // namespace n3dmm
