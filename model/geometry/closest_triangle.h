#pragma once
// Exact closest-point queries against a set of triangles through a bounding-volume hierarchy. The mesh
// hierarchy's up-sampling places every fine vertex by barycentric weights on its nearest coarse triangle.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "model/geometry/mesh.h"

namespace n3dmm {

struct ClosestPoint {
  int32_t triangle = -1;               // index into the triangle list given at construction
  std::array<float, 3> barycentric{};  // weights of the triangle's three corners: each >= 0, sum == 1
  float squaredDistance = 0;
};

// Closest point to `point` on the triangle with corners a, b, c (Ericson's regions, computed in double).
// Zero-area and collinear triangles fall back to their edges and vertices, so the result is always finite
// for finite input. The returned triangle field is -1: this is a single triangle, not a list.
ClosestPoint closestPointOnTriangle(const std::array<float, 3>& point, const std::array<float, 3>& a,
                                    const std::array<float, 3>& b, const std::array<float, 3>& c);

class ClosestTriangleTree {
 public:
  // Builds the hierarchy over the listed triangles only (positions: 3 floats per vertex; the caller may
  // pass a subset, e.g. one connected component). The corner coordinates are copied, so `positions` need
  // not outlive the tree. Throws std::runtime_error for out-of-range corner indices, non-finite corner
  // coordinates or more than INT32_MAX triangles.
  ClosestTriangleTree(const float* positions, size_t vertexCount, std::vector<Triangle> triangles);

  // The same result as closestPointOnTriangle over every triangle keeping the smallest squaredDistance,
  // ties (equal float distance) going to the lowest triangle index. Throws std::logic_error if the tree
  // has no triangles and std::runtime_error for a non-finite query point.
  ClosestPoint closest(const std::array<float, 3>& point) const;

  // Number of triangles the tree was built over.
  size_t triangleCount() const { return triangleOfSlot_.size(); }

 private:
  struct Node {
    std::array<float, 3> boxMin;
    std::array<float, 3> boxMax;
    int32_t first;  // leaf: first slot in corners_; inner node: index of the left child (right is first + 1)
    int32_t count;  // triangles in a leaf, 0 for an inner node
  };

  std::vector<Node> nodes_;              // nodes_[0] is the root
  std::vector<float> corners_;           // 9 floats per slot, slots in leaf order
  std::vector<int32_t> triangleOfSlot_;  // caller's triangle index of each slot
  double roundingSlack_ = 0;             // distance by which a computed point may stray outside its box
};

}  // namespace n3dmm
