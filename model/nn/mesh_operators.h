#pragma once
// The fixed mesh operators of a spiral network as tensors: spirals, down-sampling and up-sampling per level.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "model/geometry/mesh_hierarchy.h"
#include "model/geometry/spiral_ordering.h"
#include "model/nn/architecture.h"
#include "model/nn/cheb_conv.h"

namespace n3dmm {

// Derived once from a hierarchy and its spirals; the network modules register the tensors they use as
// buffers, so module.to() and state dicts carry them.
struct MeshOperators {
  std::vector<int64_t> vertexCounts;       // V_i per level
  std::vector<int64_t> spiralLengths;      // L_i per level
  std::vector<torch::Tensor> spirals;      // per level, int64 [V_i * L_i] row-major; value V_i: zero vertex
  std::vector<torch::Tensor> downIndices;  // per level i < last, int64 [V_{i+1}]: level-i index of each kept
  std::vector<torch::Tensor> upIndices;    // per level i < last, int64 [V_i, 3]: level-(i+1) sources
  std::vector<torch::Tensor> upWeights;    // per level i < last, float [V_i, 3]; unused slots weigh 0
  std::vector<ScaledLaplacian> laplacians; // per level: the Chebyshev convolutions' operator

  size_t levelCount() const { return vertexCounts.size(); }
};

// Converts and checks the hierarchy and its per-level spirals (one SpiralSet per level) and derives each
// level's scaled Laplacian from its triangles. Throws
// std::runtime_error naming the level and the field when sizes or indices disagree, or an up-sampling row
// has more than 3 entries or negative weights.
MeshOperators buildMeshOperators(const MeshHierarchy& hierarchy, const std::vector<SpiralSet>& spirals);

// The spirals the architecture asks for (its hops and dilation per level, references as for
// buildHierarchySpirals), then buildMeshOperators. Throws std::runtime_error when the hierarchy's level
// count differs from the architecture's.
MeshOperators buildMeshOperators(const MeshHierarchy& hierarchy, const Architecture& architecture,
                                 const std::vector<int32_t>& references = {});

}  // namespace n3dmm
