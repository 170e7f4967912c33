#include "model/metrics/sample_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "model/core/random.h"

namespace n3dmm {
namespace {

// Meshes of 5 vertices that are one fixed random shape moved along x by each offset: the mean per-vertex
// distance between two of them is exactly the difference of their offsets.
torch::Tensor translated(const std::vector<double>& offsets) {
  Random random(4);
  torch::Tensor shape = torch::empty({5, 3}, torch::kFloat32);
  for (int64_t i = 0; i < shape.numel(); ++i)
    shape.data_ptr<float>()[i] = static_cast<float>(random.uniform(-1, 1));
  torch::Tensor out = torch::empty({static_cast<int64_t>(offsets.size()), 5, 3}, torch::kFloat32);
  for (size_t k = 0; k < offsets.size(); ++k) {
    out[static_cast<int64_t>(k)] = shape;
    out[static_cast<int64_t>(k)].select(1, 0) += offsets[k];
  }
  return out;
}

TEST(SampleMetricsTest, DistancesAreMeanPerVertexEuclideanAcrossBlockBoundaries) {
  torch::Tensor a = torch::zeros({1, 2, 3});
  torch::Tensor b = torch::tensor({3.0f, 4.0f, 0.0f, 0.0f, 0.0f, 1.0f}).view({1, 2, 3});
  EXPECT_DOUBLE_EQ(meshDistances(a, b).item<double>(), 3.0);  // (5 + 1) / 2, not the flat [6] norm sqrt(26)
  EXPECT_DOUBLE_EQ(meshDistances(a.view({1, 6}), b.view({1, 6})).item<double>(), 3.0);

  // Sizes that leave partial blocks in both directions, against a plain double loop.
  torch::manual_seed(3);
  const torch::Tensor x = torch::randn({9, 7, 3});
  const torch::Tensor y = torch::randn({70, 7, 3});
  const torch::Tensor d = meshDistances(x, y);
  ASSERT_EQ(d.sizes(), (std::vector<int64_t>{9, 70}));
  const auto xs = x.to(torch::kFloat64), ys = y.to(torch::kFloat64);
  for (int64_t i = 0; i < 9; ++i) {
    for (int64_t j = 0; j < 70; ++j) {
      double sum = 0;
      for (int64_t v = 0; v < 7; ++v) sum += (xs[i][v] - ys[j][v]).norm().item<double>();
      ASSERT_NEAR(d[i][j].item<double>(), sum / 7, 1e-6) << i << ", " << j;
    }
  }
  EXPECT_THROW(meshDistances(torch::zeros({2, 7, 3}), torch::zeros({2, 8, 3})), std::invalid_argument);
  EXPECT_THROW(meshDistances(torch::zeros({2, 7}), torch::zeros({2, 7})), std::invalid_argument);
}

TEST(SampleMetricsTest, IdenticalSetsHaveZeroMmdFullCoverageAndAreDetectedAsCopies) {
  const torch::Tensor meshes = translated({0, 1, 2.5, 4, 7, 7.5});
  const SampleMetrics metrics = sampleMetrics(meshes, meshes);
  EXPECT_DOUBLE_EQ(metrics.minimumMatchingDistance, 0.0);
  EXPECT_DOUBLE_EQ(metrics.coverage, 1.0);
  // Every mesh's nearest other mesh is its copy in the other set, so 1-NN always picks the wrong set: 0, the
  // memorisation end of the scale (0.5 needs independent draws, see the tests below).
  EXPECT_DOUBLE_EQ(metrics.nearestNeighbourAccuracy, 0.0);
}

TEST(SampleMetricsTest, HandMadeSetsGiveTheHandComputedValues) {
  // Four well separated clusters: {sample, reference} at 0, two samples at 100, two references at 200 and
  // {sample, reference} at 300. The mixed pairs are misclassified, the pure pairs are not: 4 of 8 right.
  const torch::Tensor samples = translated({0, 100, 100.5, 300});
  const torch::Tensor references = translated({0.25, 200, 200.5, 300.25});
  const SampleMetrics mixed = sampleMetrics(samples, references);
  EXPECT_DOUBLE_EQ(mixed.nearestNeighbourAccuracy, 0.5);
  // Nearest samples of the references: 0.25 (0 for 0.25), 99.5 (100.5 for 200), 99.5 (300 for 200.5: nearer
  // than 100.5, 100 away) and 0.25 (300 for 300.25). Nearest references of the samples: 0.25 (for 0 and
  // 100), 200 (for 100.5: 99.5 away against 100.25) and 300.25; so 3 of 4 references are matched.
  EXPECT_NEAR(mixed.minimumMatchingDistance, (0.25 + 99.5 + 99.5 + 0.25) / 4, 1e-4);
  EXPECT_DOUBLE_EQ(mixed.coverage, 0.75);

  // Mode collapse: every sample at 0.1, references at 0..9. Samples find each other (right); reference 0
  // and 1 find a sample first (0.1 and 0.9 < 1), the others find a neighbouring reference: 18 of 20.
  const std::vector<double> collapsed(10, 0.1);
  std::vector<double> spread;
  for (int k = 0; k < 10; ++k) spread.push_back(k);
  const SampleMetrics collapse = sampleMetrics(translated(collapsed), translated(spread));
  EXPECT_DOUBLE_EQ(collapse.coverage, 0.1);
  EXPECT_NEAR(collapse.minimumMatchingDistance, (0.1 + 45 - 0.9) / 10, 1e-4);
  EXPECT_DOUBLE_EQ(collapse.nearestNeighbourAccuracy, 0.9);

  // Far apart sets are told apart perfectly.
  const SampleMetrics apart = sampleMetrics(translated({0, 1, 2}), translated({50, 51, 52}));
  EXPECT_DOUBLE_EQ(apart.nearestNeighbourAccuracy, 1.0);
  EXPECT_NEAR(apart.minimumMatchingDistance, (48 + 49 + 50) / 3.0, 1e-4);
}

TEST(SampleMetricsTest, IndependentDrawsOfOneDistributionScoreNearOneHalf) {
  torch::manual_seed(8);
  const torch::Tensor a = torch::randn({300, 6, 3});
  const torch::Tensor b = torch::randn({300, 6, 3});
  const SampleMetrics same = sampleMetrics(a, b);
  EXPECT_NEAR(same.nearestNeighbourAccuracy, 0.5, 0.07);
  const SampleMetrics shifted = sampleMetrics(a, b * 0.5 + 1.5);
  EXPECT_GT(shifted.nearestNeighbourAccuracy, 0.9);
  EXPECT_GT(shifted.minimumMatchingDistance, same.minimumMatchingDistance);
}

TEST(SampleMetricsTest, InconsistentMatricesAreRejected) {
  EXPECT_THROW(sampleMetricsFromDistances(torch::zeros({2, 3}), torch::zeros({3, 3}), torch::zeros({3, 3})),
               std::invalid_argument);
  EXPECT_THROW(sampleMetricsFromDistances(torch::zeros({0, 3}), torch::zeros({0, 0}), torch::zeros({3, 3})),
               std::invalid_argument);
}

}  // namespace
}  // namespace n3dmm
