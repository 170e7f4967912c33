#pragma once
// The spiral-ordering ablations of the paper's table 2 (after Lim et al.): during training each vertex's
// spiral may start at a random vertex of its first ring (orientation kept), drawn once per mesh, once per
// epoch, or per mesh and epoch, against the paper's fixed ordering.
#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "model/geometry/mesh_hierarchy.h"
#include "model/geometry/spiral_ordering.h"
#include "model/nn/architecture.h"
#include "model/nn/spiral_autoencoder.h"

namespace n3dmm {

enum class SpiralOrder { Fixed, RandomPerMesh, RandomPerEpoch, RandomPerMeshAndEpoch };

// fixed, random-per-mesh, random-per-epoch, random-per-mesh-and-epoch; parse throws std::invalid_argument
// listing them.
std::string spiralOrderName(SpiralOrder order);
SpiralOrder parseSpiralOrder(const std::string& name);

// The key that decides a training mesh's orderings in an epoch: per mesh it ignores the epoch, per epoch
// the mesh, so equal keys mean equal orderings.
uint64_t spiralOrderKey(SpiralOrder order, uint64_t seed, int64_t meshIndex, int64_t epoch);

// Draws per-sample spirals among every vertex's alternatives on every level.
class SpiralOrderSampler {
 public:
  // spirals: the fixed sets of the hierarchy's levels, built with the architecture's hops and dilation.
  SpiralOrderSampler(const MeshHierarchy& hierarchy, const std::vector<SpiralSet>& spirals,
                     const Architecture& architecture);

  // One key per sample; each vertex's start is a hash of (key, level, vertex) over its choices.
  SampleSpirals draw(const std::vector<uint64_t>& keys) const;

 private:
  std::vector<SpiralAlternatives> levels_;
};

}  // namespace n3dmm
