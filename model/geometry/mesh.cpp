#include "model/geometry/mesh.h"

#include <algorithm>
#include <numeric>

namespace n3dmm {
namespace {

int32_t findRoot(std::vector<int32_t>& parent, int32_t v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];
    v = parent[v];
  }
  return v;
}

}  // namespace

Components connectedComponents(size_t vertexCount, const std::vector<Triangle>& triangles) {
  std::vector<int32_t> parent(vertexCount);
  std::iota(parent.begin(), parent.end(), 0);
  for (const Triangle& t : triangles) {
    for (int k = 1; k < 3; ++k) {
      int32_t a = findRoot(parent, t[0]);
      int32_t b = findRoot(parent, t[k]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  Components components;
  components.labelOfVertex.assign(vertexCount, -1);
  std::vector<int32_t> labelOfRoot(vertexCount, -1);
  for (size_t v = 0; v < vertexCount; ++v) {
    int32_t root = findRoot(parent, static_cast<int32_t>(v));
    if (labelOfRoot[root] < 0) labelOfRoot[root] = components.count++;
    components.labelOfVertex[v] = labelOfRoot[root];
  }
  return components;
}

BoundingBox boundingBox(const float* positions, size_t vertexCount) {
  BoundingBox box;
  if (vertexCount == 0) return box;
  for (int c = 0; c < 3; ++c) box.min[c] = box.max[c] = positions[c];
  for (size_t v = 1; v < vertexCount; ++v) {
    for (int c = 0; c < 3; ++c) {
      box.min[c] = std::min(box.min[c], positions[3 * v + c]);
      box.max[c] = std::max(box.max[c], positions[3 * v + c]);
    }
  }
  return box;
}

}  // namespace n3dmm
