#include "model/geometry/icosphere.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace n3dmm {

UnitIcosphere unitIcosphere(int level) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  UnitIcosphere sphere;
  std::vector<Vec3d>& vertices = sphere.vertices;
  std::vector<Triangle>& triangles = sphere.triangles;
  vertices = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
              {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  triangles = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
               {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
               {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (Vec3d& v : vertices) v = normalized(v);
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int32_t, int32_t>, int32_t> midpoints;
    auto midpoint = [&](int32_t a, int32_t b) {
      const auto key = std::minmax(a, b);
      const auto found = midpoints.find(key);
      if (found != midpoints.end()) return found->second;
      vertices.push_back(normalized(vertices[a] + vertices[b]));
      const auto index = static_cast<int32_t>(vertices.size() - 1);
      midpoints[key] = index;
      return index;
    };
    std::vector<Triangle> finer;
    for (const Triangle& t : triangles) {
      const int32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      finer.push_back({t[0], ab, ca});
      finer.push_back({t[1], bc, ab});
      finer.push_back({t[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    triangles.swap(finer);
  }
  // Rotate about x so that vertex 5, (0, 1, g), lands on +z.
  const double angle = std::atan2(1.0, g);
  const double c = std::cos(angle), s = std::sin(angle);
  for (Vec3d& v : vertices) v = {v.x, c * v.y - s * v.z, s * v.y + c * v.z};
  return sphere;
}

}  // namespace n3dmm
