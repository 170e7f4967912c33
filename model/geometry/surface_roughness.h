#pragma once
// Surface roughness of meshes in one topology: the length of the uniform Laplacian, |p_i - mean of the
// neighbours of i|, averaged over the vertices that have neighbours. Near zero on a smooth, finely meshed
// surface; speckle noise, lumps and stair-steps raise it. Comparing a reconstruction's with its ground
// truth's tells whether a model adds noise.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "model/geometry/mesh.h"

namespace n3dmm {

class SurfaceRoughness {
 public:
  // The neighbours come from the topology's triangles (vertices of no triangle do not count).
  explicit SurfaceRoughness(const Mesh& topology);

  // Mean uniform-Laplacian length of one mesh (vertexCount() * 3 floats), in data units.
  double of(const float* positions) const;
  // Mean over count meshes stored one after the other.
  double meanOf(const float* positions, size_t count) const;
  size_t vertexCount() const { return offsets_.size() - 1; }

 private:
  std::vector<int64_t> offsets_;     // compressed rows: neighbours of vertex i are [offsets_[i], offsets_[i + 1])
  std::vector<int32_t> neighbours_;
  size_t connectedVertices_ = 0;
};

}  // namespace n3dmm
