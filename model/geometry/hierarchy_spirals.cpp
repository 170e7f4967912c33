#include "model/geometry/hierarchy_spirals.h"

#include <limits>
#include <stdexcept>
#include <string>

namespace n3dmm {
namespace {

int valueForLevel(const std::vector<int>& values, size_t level, size_t levelCount, const char* name) {
  if (values.empty()) return 1;
  if (values.size() == 1) return values.front();
  if (values.size() != levelCount) {
    throw std::invalid_argument(std::string("--") + name + ": expected 1 or " + std::to_string(levelCount) +
                                " values (one per level), got " + std::to_string(values.size()));
  }
  return values[level];
}

std::vector<int32_t> nearestPerComponent(const HierarchyLevel& level, const Mesh& base,
                                         const std::vector<int32_t>& baseReferences) {
  std::vector<int32_t> references(baseReferences.size(), -1);
  std::vector<double> bestDistance(baseReferences.size(), std::numeric_limits<double>::infinity());
  for (size_t v = 0; v < level.mesh.vertexCount(); ++v) {
    const int32_t c = level.componentOfVertex[v];
    const size_t r = static_cast<size_t>(baseReferences[c]);
    double distance = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = static_cast<double>(level.mesh.positions[3 * v + k]) - base.positions[3 * r + k];
      distance += d * d;
    }
    if (distance < bestDistance[c]) {
      bestDistance[c] = distance;
      references[c] = static_cast<int32_t>(v);
    }
  }
  return references;
}

}  // namespace

std::vector<SpiralSet> buildHierarchySpirals(const MeshHierarchy& hierarchy, const HierarchySpiralOptions& options) {
  const size_t levelCount = hierarchy.levels.size();
  std::vector<SpiralSet> spirals;
  std::vector<int32_t> baseReferences;
  for (size_t level = 0; level < levelCount; ++level) {
    SpiralOptions spiralOptions;
    spiralOptions.hops = valueForLevel(options.hops, level, levelCount, "hops");
    spiralOptions.dilation = valueForLevel(options.dilation, level, levelCount, "dilation");
    if (level == 0) {
      spiralOptions.references = options.references;
    } else {
      spiralOptions.references = nearestPerComponent(hierarchy.levels[level], hierarchy.levels[0].mesh, baseReferences);
      // Should decimation ever split a component, its new parts choose their own reference.
      spiralOptions.chooseMissingReferences = true;
    }
    spirals.push_back(buildSpirals(hierarchy.levels[level].mesh, spiralOptions));
    if (level == 0) baseReferences = spirals.back().references;
  }
  return spirals;
}

}  // namespace n3dmm
