#include "model/nn/spiral_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <set>
#include <vector>

#include "model/geometry/hierarchy_spirals.h"
#include "model/nn/spiral_conv.h"
#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

using testing::sphereMesh;

Architecture twoLevelArchitecture(int hops) {
  Architecture a;
  a.preset = "custom";
  a.factors = {4};
  a.encoderFilters = {4};
  a.decoderFilters = {4, 4};
  a.hops = {hops, 1};
  a.dilation = {1, 1};
  a.latentSize = 4;
  a.validate();
  return a;
}

struct OrderSetup {
  explicit OrderSetup(int hops = 1) : architecture(twoLevelArchitecture(hops)) {
    hierarchy = buildMeshHierarchy(sphereMesh(8, 12, 1.0f), architecture.factors);
    HierarchySpiralOptions options;
    options.hops = architecture.hops;
    options.dilation = architecture.dilation;
    spirals = buildHierarchySpirals(hierarchy, options);
  }
  Architecture architecture;
  MeshHierarchy hierarchy;
  std::vector<SpiralSet> spirals;
};

TEST(SpiralOrder, NamesRoundTripAndUnknownNamesAreRefused) {
  for (SpiralOrder order : {SpiralOrder::Fixed, SpiralOrder::RandomPerMesh, SpiralOrder::RandomPerEpoch,
                            SpiralOrder::RandomPerMeshAndEpoch}) {
    EXPECT_EQ(parseSpiralOrder(spiralOrderName(order)), order);
  }
  try {
    parseSpiralOrder("random");
    FAIL() << "accepted 'random'";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("random-per-mesh-and-epoch"), std::string::npos) << error.what();
  }
}

// Each alternative starts its first ring at another 1-ring vertex and walks the same way round: on a closed
// surface with one ring, the 1-ring part is a rotation of the fixed spiral's.
TEST(SpiralOrder, AlternativesRotateTheFirstRingAndKeepTheOrientation) {
  const OrderSetup setup;
  const Mesh& mesh = setup.hierarchy.levels[0].mesh;
  const SpiralSet& fixed = setup.spirals[0];
  const SpiralAlternatives alternatives = buildSpiralAlternatives(mesh, fixed, 1, 1);
  ASSERT_EQ(alternatives.vertexCount, mesh.vertexCount());
  ASSERT_EQ(alternatives.length, fixed.length);
  const auto length = static_cast<size_t>(fixed.length);
  std::vector<std::set<int32_t>> neighbours(mesh.vertexCount());
  for (const Triangle& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      neighbours[t[k]].insert(t[(k + 1) % 3]);
      neighbours[t[(k + 1) % 3]].insert(t[k]);
    }
  }
  size_t rotationsChecked = 0;
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    ASSERT_TRUE(std::equal(fixed.spiral(v), fixed.spiral(v) + length, alternatives.spiral(v, 0))) << "vertex " << v;
    const size_t degree = neighbours[v].size();
    // Only a spiral holding its whole ring (not truncated) compares as a rotation.
    if (degree + 1 > length) continue;
    const std::vector<int32_t> ring(fixed.spiral(v) + 1, fixed.spiral(v) + 1 + degree);
    EXPECT_EQ(alternatives.choiceCount[v], static_cast<int32_t>(degree)) << "vertex " << v;
    std::set<int32_t> firsts;
    for (int c = 0; c < alternatives.choiceCount[v]; ++c) {
      const int32_t* spiral = alternatives.spiral(v, c);
      EXPECT_EQ(spiral[0], static_cast<int32_t>(v));
      firsts.insert(spiral[1]);
      const auto at = std::find(ring.begin(), ring.end(), spiral[1]);
      ASSERT_NE(at, ring.end());
      const size_t shift = static_cast<size_t>(at - ring.begin());
      for (size_t k = 0; k < degree; ++k) {
        EXPECT_EQ(spiral[1 + k], ring[(shift + k) % degree]) << "vertex " << v << " choice " << c << " slot " << k;
      }
    }
    EXPECT_EQ(firsts.size(), degree) << "vertex " << v << ": every 1-ring vertex starts one alternative";
    ++rotationsChecked;
  }
  EXPECT_GT(rotationsChecked, mesh.vertexCount() / 2);
}

// With two rings the outer ring follows the new start: alternatives hold the same vertices, reordered.
TEST(SpiralOrder, TwoRingAlternativesHoldTheSameVerticesInAnotherOrder) {
  const OrderSetup setup(2);
  const Mesh& mesh = setup.hierarchy.levels[0].mesh;
  const SpiralSet& fixed = setup.spirals[0];
  const SpiralAlternatives alternatives = buildSpiralAlternatives(mesh, fixed, 2, 1);
  size_t reordered = 0;
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    const int32_t* base = fixed.spiral(v);
    if (std::count(base, base + fixed.length, fixed.paddingIndex()) > 0) continue;
    for (int c = 1; c < alternatives.choiceCount[v]; ++c) {
      const int32_t* spiral = alternatives.spiral(v, c);
      EXPECT_FALSE(std::equal(base, base + fixed.length, spiral)) << "vertex " << v << " choice " << c;
      ++reordered;
    }
  }
  EXPECT_GT(reordered, 0u);
}

TEST(SpiralOrder, KeysFollowTheVariant) {
  const uint64_t seed = 5;
  EXPECT_EQ(spiralOrderKey(SpiralOrder::RandomPerMesh, seed, 3, 0), spiralOrderKey(SpiralOrder::RandomPerMesh, seed, 3, 7));
  EXPECT_NE(spiralOrderKey(SpiralOrder::RandomPerMesh, seed, 3, 0), spiralOrderKey(SpiralOrder::RandomPerMesh, seed, 4, 0));
  EXPECT_EQ(spiralOrderKey(SpiralOrder::RandomPerEpoch, seed, 3, 2), spiralOrderKey(SpiralOrder::RandomPerEpoch, seed, 9, 2));
  EXPECT_NE(spiralOrderKey(SpiralOrder::RandomPerEpoch, seed, 3, 2), spiralOrderKey(SpiralOrder::RandomPerEpoch, seed, 3, 3));
  const uint64_t both = spiralOrderKey(SpiralOrder::RandomPerMeshAndEpoch, seed, 3, 2);
  EXPECT_NE(both, spiralOrderKey(SpiralOrder::RandomPerMeshAndEpoch, seed, 4, 2));
  EXPECT_NE(both, spiralOrderKey(SpiralOrder::RandomPerMeshAndEpoch, seed, 3, 3));
  EXPECT_NE(both, spiralOrderKey(SpiralOrder::RandomPerMeshAndEpoch, seed + 1, 3, 2));
}

TEST(SpiralOrder, DrawsAreReproducibleAlternativesSpreadOverTheChoices) {
  const OrderSetup setup;
  const SpiralOrderSampler sampler(setup.hierarchy, setup.spirals, setup.architecture);
  const std::vector<uint64_t> keys = {11, 12, 11};
  const SampleSpirals drawn = sampler.draw(keys);
  ASSERT_EQ(drawn.size(), 2u);
  for (size_t level = 0; level < 2; ++level) {
    const SpiralSet& fixed = setup.spirals[level];
    const SpiralAlternatives alternatives = buildSpiralAlternatives(setup.hierarchy.levels[level].mesh, fixed, 1, 1);
    const int64_t width = static_cast<int64_t>(fixed.vertexCount) * fixed.length;
    ASSERT_EQ(drawn[level].sizes(), (std::vector<int64_t>{3, width}));
    EXPECT_TRUE(torch::equal(drawn[level][0], drawn[level][2])) << "same key, same orderings";
    EXPECT_FALSE(torch::equal(drawn[level][0], drawn[level][1])) << "level " << level;
    std::vector<int> chosen(static_cast<size_t>(alternatives.maxChoices), 0);
    const torch::Tensor first = drawn[level][0].contiguous();
    const auto rows = first.accessor<int64_t, 1>();
    for (size_t v = 0; v < fixed.vertexCount; ++v) {
      int match = -1;
      for (int c = 0; c < alternatives.choiceCount[v] && match < 0; ++c) {
        const int32_t* spiral = alternatives.spiral(v, c);
        bool same = true;
        for (int l = 0; l < fixed.length; ++l) same = same && rows[static_cast<int64_t>(v) * fixed.length + l] == spiral[l];
        if (same) match = c;
      }
      ASSERT_GE(match, 0) << "level " << level << " vertex " << v << " drew no alternative";
      ++chosen[static_cast<size_t>(match)];
    }
    if (level == 0) {
      // About 1/6 of the vertices keep the fixed start; far from all of them.
      EXPECT_LT(chosen[0], static_cast<int>(fixed.vertexCount) / 2);
      EXPECT_GT(chosen[1], 0);
    }
  }
}

TEST(SpiralOrder, RefusesChebyshevNetworks) {
  OrderSetup setup;
  setup.architecture.convolution = "cheb";
  EXPECT_THROW(SpiralOrderSampler(setup.hierarchy, setup.spirals, setup.architecture), std::invalid_argument);
}

torch::Tensor asTensor(const int32_t* indices, size_t count) {
  return torch::tensor(std::vector<int64_t>(indices, indices + count), torch::kInt64);
}

// Per-sample orderings: sample b through the shared kernel equals a convolution built on b's spirals, for
// the output and all gradients.
TEST(SpiralOrder, PerSampleSpiralsActLikeAConvolutionOnEachSamplesOrdering) {
  const OrderSetup setup;
  const SpiralSet& fixed = setup.spirals[0];
  const auto v = static_cast<int64_t>(fixed.vertexCount);
  const SpiralOrderSampler sampler(setup.hierarchy, setup.spirals, setup.architecture);
  const torch::Tensor drawn = sampler.draw({21, 22})[0];
  torch::manual_seed(4);
  SpiralConv shared(SpiralConvOptions(3, 5, asTensor(fixed.indices.data(), fixed.indices.size()), v, fixed.length));
  shared->to(torch::kFloat64);
  const torch::Tensor x = torch::randn({2, v, 3}, torch::kFloat64).requires_grad_(true);
  const torch::Tensor r = torch::randn({2, v, 5}, torch::kFloat64);
  const torch::Tensor y = shared->forward(x, drawn);
  (y * r).sum().backward();
  for (int64_t b = 0; b < 2; ++b) {
    SCOPED_TRACE(b);
    SpiralConv single(SpiralConvOptions(3, 5, drawn[b].clone(), v, fixed.length));
    single->to(torch::kFloat64);
    {
      torch::NoGradGuard noGrad;
      single->linear()->weight.copy_(shared->linear()->weight);
      single->linear()->bias.copy_(shared->linear()->bias);
    }
    const torch::Tensor xb = x.detach().narrow(0, b, 1).clone().requires_grad_(true);
    const torch::Tensor yb = single->forward(xb);
    EXPECT_LT((yb[0] - y[b]).abs().max().item<double>(), 1e-12);
    (yb * r.narrow(0, b, 1)).sum().backward();
    EXPECT_LT((xb.grad()[0] - x.grad()[b]).abs().max().item<double>(), 1e-12);
  }
  EXPECT_FALSE(torch::allclose(y, shared->forward(x)));  // the draw did change something
  EXPECT_THROW(shared->forward(x, drawn.narrow(0, 0, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace n3dmm
