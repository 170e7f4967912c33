#pragma once
// Spirals on every level of a mesh hierarchy, with references carried consistently down the levels.
#include <vector>

#include "model/geometry/mesh_hierarchy.h"
#include "model/geometry/spiral_ordering.h"

namespace n3dmm {

struct HierarchySpiralOptions {
  std::vector<int> hops;                  // per level (levels.size() values), or one value for all; default 1
  std::vector<int> dilation;              // per level, or one value for all; default 1
  std::vector<int32_t> references;        // level-0 reference per component; empty: chosen on level 0
};

// Level 0 uses the given (or chosen) references; each coarser level uses, per component, the kept
// vertex nearest to the level-0 reference (the reference itself whenever it survives), so every level's
// spirals start toward the same place on the shape.
std::vector<SpiralSet> buildHierarchySpirals(const MeshHierarchy& hierarchy, const HierarchySpiralOptions& options);

}  // namespace n3dmm
