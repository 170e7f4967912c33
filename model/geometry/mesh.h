#pragma once
// A triangle mesh with a fixed vertex order: the shared topology every sample of a dataset follows.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace n3dmm {

using Triangle = std::array<int32_t, 3>;

struct Mesh {
  std::vector<float> positions;      // x, y, z per vertex (vertexCount() * 3 floats)
  std::vector<Triangle> triangles;   // counter-clockwise seen from outside; indices < vertexCount()

  size_t vertexCount() const { return positions.size() / 3; }
  size_t triangleCount() const { return triangles.size(); }
};

// Connected components over triangle connectivity. Vertices referenced by no triangle form one
// component each. Labels are numbered in order of each component's lowest vertex index.
struct Components {
  std::vector<int32_t> labelOfVertex;
  int32_t count = 0;
};
Components connectedComponents(size_t vertexCount, const std::vector<Triangle>& triangles);

// Axis-aligned bounding box of the positions; {0,0,0},{0,0,0} for an empty array.
struct BoundingBox {
  std::array<float, 3> min{0, 0, 0};
  std::array<float, 3> max{0, 0, 0};
};
BoundingBox boundingBox(const float* positions, size_t vertexCount);

}  // namespace n3dmm
