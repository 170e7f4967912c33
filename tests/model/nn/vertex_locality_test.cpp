#include "model/nn/vertex_locality.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "model/data/synthetic_heads.h"
#include "model/geometry/hierarchy_spirals.h"
#include "model/nn/spiral_autoencoder.h"

namespace n3dmm {
namespace {

// The share of a level's triangle edges whose ends lie in different halves of the index range: what the
// threads splitting a mesh's rows in two read from each other.
double edgesAcrossHalves(const ScaledLaplacian& laplacian) {
  const int64_t* rowStart = laplacian.rowStart.data_ptr<int64_t>();
  const int64_t* columns = laplacian.columns.data_ptr<int64_t>();
  const int64_t half = laplacian.vertexCount / 2;
  int64_t across = 0;
  for (int64_t v = 0; v < laplacian.vertexCount; ++v) {
    for (int64_t e = rowStart[v]; e < rowStart[v + 1]; ++e) across += (v < half) != (columns[e] < half);
  }
  return static_cast<double>(across) / static_cast<double>(rowStart[laplacian.vertexCount]);
}

struct DefaultHead {
  Architecture architecture = Architecture::fromPreset("simple", 8);
  MeshHierarchy hierarchy = buildMeshHierarchy(SyntheticHeadModel().templateMesh(), architecture.factors);
  MeshOperators operators = buildMeshOperators(hierarchy, architecture);
};

TEST(VertexLocality, EveryLevelIsRenumberedByAPermutationThatKeepsNeighboursClose) {
  const DefaultHead head;
  const RenumberedOperators renumbered = renumberForLocality(head.operators);
  ASSERT_EQ(renumbered.levels.size(), head.operators.levelCount());
  for (size_t level = 0; level < head.operators.levelCount(); ++level) {
    const LevelNumbering& numbering = renumbered.levels[level];
    const int64_t count = head.operators.vertexCounts[level];
    ASSERT_EQ(numbering.order.numel(), count);
    EXPECT_TRUE(torch::equal(std::get<0>(numbering.order.sort()), torch::arange(count, torch::kInt64))) << level;
    EXPECT_TRUE(torch::equal(numbering.rank.index_select(0, numbering.order), torch::arange(count, torch::kInt64)));
    EXPECT_EQ(numbering.rankAndPadding[count].item<int64_t>(), count);
    // The same neighbourhoods, fewer of them split between two halves of the rows.
    EXPECT_TRUE(torch::equal(std::get<0>(renumbered.operators.laplacians[level].values.sort()),
                             std::get<0>(head.operators.laplacians[level].values.sort())));
    if (count >= 1000) {
      EXPECT_LT(edgesAcrossHalves(renumbered.operators.laplacians[level]), 0.05) << level;
      EXPECT_GT(edgesAcrossHalves(head.operators.laplacians[level]), 0.15) << level;
    }
  }
  // Deterministic: the ranks of a distributed run must agree.
  EXPECT_TRUE(torch::equal(renumberForLocality(head.operators).levels[0].order, renumbered.levels[0].order));
}

TEST(VertexLocality, ANetworkOnTheRenumberedLevelsComputesWhatTheSameOperationsDoInTheTemplatesOrder) {
  const DefaultHead head;
  torch::manual_seed(3);
  SpiralAutoencoder network(head.architecture, head.operators);
  network->eval();
  torch::NoGradGuard noGrad;
  const int64_t v = head.operators.vertexCounts[0];
  const torch::Tensor x = torch::randn({2, v, 3});
  // A vertex's spiral lists the same neighbours in either numbering, so the first layer's output at a
  // vertex is the same; the whole network then gives the same code and the same mesh row by row.
  const RenumberedOperators renumbered = renumberForLocality(head.operators);
  SpiralConv inTemplateOrder(SpiralConvOptions(3, 4, head.operators.spirals[0], v, head.operators.spiralLengths[0]));
  SpiralConv renumberedConv(
      SpiralConvOptions(3, 4, renumbered.operators.spirals[0], v, renumbered.operators.spiralLengths[0]));
  renumberedConv->linear()->weight.copy_(inTemplateOrder->linear()->weight);
  renumberedConv->linear()->bias.copy_(inTemplateOrder->linear()->bias);
  const torch::Tensor order = renumbered.levels[0].order;
  EXPECT_TRUE(torch::allclose(renumberedConv->forward(x.index_select(1, order)),
                              inTemplateOrder->forward(x).index_select(1, order), 1e-6, 1e-6));
  // Per-sample spirals (the ordering ablation) are renumbered like the fixed ones: the fixed spirals given
  // as every sample's make the network compute what it computes without them.
  SampleSpirals perSample;
  for (size_t level = 0; level < head.operators.levelCount(); ++level) {
    perSample.push_back(head.operators.spirals[level].view({1, -1}).expand({2, -1}).contiguous());
  }
  EXPECT_TRUE(torch::equal(renumberedSpirals(perSample[0], renumbered.levels[0]),
                           renumbered.operators.spirals[0].view({1, -1}).expand({2, -1})));
  EXPECT_TRUE(torch::allclose(network->forward(x, perSample), network->forward(x), 1e-5, 1e-5));
}

}  // namespace
}  // namespace n3dmm
