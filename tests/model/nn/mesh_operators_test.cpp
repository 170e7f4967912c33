#include "model/nn/mesh_operators.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "model/geometry/hierarchy_spirals.h"
#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

MeshHierarchy gridHierarchy() {
  return buildMeshHierarchy(testing::gridMesh(9, 7), {4, 2});
}

TEST(MeshOperators, ConvertsEveryLevelExactly) {
  const MeshHierarchy hierarchy = gridHierarchy();
  const std::vector<SpiralSet> spirals = buildHierarchySpirals(hierarchy, {});
  const MeshOperators operators = buildMeshOperators(hierarchy, spirals);
  ASSERT_EQ(operators.levelCount(), 3u);
  ASSERT_EQ(operators.downIndices.size(), 2u);
  ASSERT_EQ(operators.upIndices.size(), 2u);
  for (size_t level = 0; level < 3; ++level) {
    const int64_t v = static_cast<int64_t>(hierarchy.levels[level].mesh.vertexCount());
    EXPECT_EQ(operators.vertexCounts[level], v);
    EXPECT_EQ(operators.spiralLengths[level], spirals[level].length);
    const torch::Tensor& s = operators.spirals[level];
    ASSERT_EQ(s.scalar_type(), torch::kInt64);
    ASSERT_EQ(s.numel(), v * spirals[level].length);
    for (int64_t k = 0; k < s.numel(); ++k) EXPECT_EQ(s[k].item<int64_t>(), spirals[level].indices[k]);
    if (level == 2) break;
    const std::vector<int32_t>& kept = hierarchy.keptVertices[level];
    ASSERT_EQ(operators.downIndices[level].numel(), static_cast<int64_t>(kept.size()));
    for (size_t j = 0; j < kept.size(); ++j)
      EXPECT_EQ(operators.downIndices[level][j].item<int64_t>(), kept[j]);
  }
}

TEST(MeshOperators, UpSamplingRowsHaveThreeSlotsPaddedWithZeroWeightOnAValidIndex) {
  const MeshHierarchy hierarchy = gridHierarchy();
  const MeshOperators operators = buildMeshOperators(hierarchy, buildHierarchySpirals(hierarchy, {}));
  for (size_t level = 0; level < 2; ++level) {
    const SparseMatrix& u = hierarchy.up[level];
    const torch::Tensor& indices = operators.upIndices[level];
    const torch::Tensor& weights = operators.upWeights[level];
    ASSERT_EQ(indices.sizes(), (std::vector<int64_t>{static_cast<int64_t>(u.rows), 3}));
    ASSERT_EQ(weights.scalar_type(), torch::kFloat32);
    bool sawShortRow = false;
    for (size_t r = 0; r < u.rows; ++r) {
      const int32_t begin = u.rowStart[r], count = u.rowStart[r + 1] - begin;
      sawShortRow |= count < 3;
      for (int32_t slot = 0; slot < 3; ++slot) {
        const int64_t index = indices[static_cast<int64_t>(r)][slot].item<int64_t>();
        const float weight = weights[static_cast<int64_t>(r)][slot].item<float>();
        EXPECT_GE(index, 0);
        EXPECT_LT(index, operators.vertexCounts[level + 1]);
        if (slot < count) {
          EXPECT_EQ(index, u.columns[begin + slot]);
          EXPECT_EQ(weight, u.values[begin + slot]);
        } else {
          EXPECT_EQ(weight, 0.0f);
        }
      }
    }
    EXPECT_TRUE(sawShortRow) << "kept vertices have single-entry rows";
  }
}

TEST(MeshOperators, RejectsInconsistentInputs) {
  const MeshHierarchy hierarchy = gridHierarchy();
  std::vector<SpiralSet> spirals = buildHierarchySpirals(hierarchy, {});
  EXPECT_THROW(buildMeshOperators(hierarchy, std::vector<SpiralSet>(spirals.begin(), spirals.end() - 1)),
               std::runtime_error);
  std::vector<SpiralSet> badIndex = spirals;
  badIndex[1].indices[0] = static_cast<int32_t>(badIndex[1].vertexCount) + 1;
  EXPECT_THROW(buildMeshOperators(hierarchy, badIndex), std::runtime_error);
  std::vector<SpiralSet> swapped = spirals;
  std::swap(swapped[0], swapped[1]);
  EXPECT_THROW(buildMeshOperators(hierarchy, swapped), std::runtime_error);
  MeshHierarchy fourEntries = hierarchy;  // row 0 gets three more entries
  SparseMatrix& u = fourEntries.up[0];
  u.columns.insert(u.columns.begin(), {0, 0, 0});
  u.values.insert(u.values.begin(), {0.25f, 0.25f, 0.25f});
  for (size_t r = 1; r < u.rowStart.size(); ++r) u.rowStart[r] += 3;
  EXPECT_THROW(buildMeshOperators(fourEntries, spirals), std::runtime_error);
  MeshHierarchy negative = hierarchy;
  negative.up[1].values[0] = -0.5f;
  EXPECT_THROW(buildMeshOperators(negative, spirals), std::runtime_error);
  EXPECT_THROW(buildMeshOperators(hierarchy, Architecture::fromPreset("simple", 8)), std::runtime_error);
}

}  // namespace
}  // namespace n3dmm
