#include "model/nn/pca.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

namespace n3dmm {
namespace {

// n samples of dimension d on a rank-r affine subspace with decaying spread along its directions.
torch::Tensor lowRankData(int64_t n, int64_t d, int64_t rank, uint64_t seed) {
  torch::manual_seed(seed);
  const torch::Tensor spread = torch::pow(torch::arange(1, rank + 1, torch::kFloat64), -1.0) * 3;
  const torch::Tensor codes = torch::randn({n, rank}, torch::kFloat64) * spread;
  const torch::Tensor basis = torch::randn({rank, d}, torch::kFloat64);
  return (codes.mm(basis) + torch::randn({d}, torch::kFloat64)).to(torch::kFloat32);
}

double maxAbs(const torch::Tensor& t) {
  return t.abs().max().item<double>();
}

void expectValidModel(const PcaModel& pca, int64_t d, int64_t components) {
  ASSERT_EQ(pca.mean.sizes(), (std::vector<int64_t>{d}));
  ASSERT_EQ(pca.components.sizes(), (std::vector<int64_t>{components, d}));
  ASSERT_EQ(pca.variances.sizes(), (std::vector<int64_t>{components}));
  EXPECT_LT(maxAbs(pca.components.mm(pca.components.t()) - torch::eye(components)), 1e-5)
      << "not orthonormal";
  for (int64_t i = 0; i + 1 < components; ++i) {
    EXPECT_GE(pca.variances[i].item<float>(), pca.variances[i + 1].item<float>())
        << "variances not sorted at " << i;
  }
  EXPECT_GE(pca.variances.min().item<float>(), 0.0f);
}

TEST(PcaModel, ReconstructsDataOfKnownRankExactly) {
  // Gram path (N < D) with more components than the rank, and covariance path (N >= D).
  for (const auto& [n, d] : {std::pair<int64_t, int64_t>{40, 90}, {150, 24}}) {
    SCOPED_TRACE(std::to_string(n) + " x " + std::to_string(d));
    const torch::Tensor data = lowRankData(n, d, 5, 1);
    const PcaModel pca = PcaModel::fit(data, 8);
    expectValidModel(pca, d, 8);
    const torch::Tensor reconstructed = pca.decode(pca.encode(data));
    EXPECT_LT(maxAbs(reconstructed - data), 1e-4 * maxAbs(data));
    // Five components hold all the variance; the rest hold none.
    const torch::Tensor ratio = pca.explainedVarianceRatio();
    EXPECT_NEAR(ratio.narrow(0, 0, 5).sum().item<double>(), 1.0, 1e-6);
    EXPECT_LT(ratio.narrow(0, 5, 3).sum().item<double>(), 1e-6);
    // With exactly the rank, the leading codes alone suffice too.
    const torch::Tensor leading = pca.encode(data).narrow(1, 0, 5);
    EXPECT_LT(maxAbs(pca.decode(leading) - data), 1e-4 * maxAbs(data));
  }
}

TEST(PcaModel, MatchesTheSingularValueDecomposition) {
  // 400 samples with 5 components: the Gram path through subspace iteration (block much smaller than N).
  torch::manual_seed(2);
  const int64_t n = 400, d = 600;
  const torch::Tensor spread = torch::pow(torch::arange(1, 61, torch::kFloat32), -1.5) * 5;
  const torch::Tensor data =
      (torch::randn({n, 60}) * spread).mm(torch::randn({60, d})) + 0.01 * torch::randn({n, d});
  const PcaModel pca = PcaModel::fit(data, 5);
  expectValidModel(pca, d, 5);
  const torch::Tensor centred = (data - data.mean(0)).to(torch::kFloat64);
  const auto [u, s, vt] = torch::linalg_svd(centred, false);
  const torch::Tensor variances = s.narrow(0, 0, 5).pow(2) / (n - 1);
  EXPECT_LT(maxAbs(pca.variances.to(torch::kFloat64) / variances - 1), 1e-4);
  const torch::Tensor alignment =
      pca.components.to(torch::kFloat64).mm(vt.narrow(0, 0, 5).t()).abs().diagonal();
  EXPECT_GT(alignment.min().item<double>(), 1 - 1e-4);
  EXPECT_NEAR(pca.totalVariance, s.pow(2).sum().item<double>() / (n - 1), 1e-4 * pca.totalVariance);
  // Each component's largest entry is positive: the sign is fixed, not left to the solver.
  const torch::Tensor largest = pca.components.abs().argmax(1, true);
  EXPECT_TRUE((pca.components.gather(1, largest) > 0).all().item<bool>());
}

TEST(PcaModel, EncodeDecodeRoundTripAndFlatteningOfMeshes) {
  const torch::Tensor data = lowRankData(30, 36, 6, 3).view({30, 12, 3});
  const PcaModel pca = PcaModel::fit(data, 6);
  EXPECT_EQ(pca.dimension(), 36);
  const torch::Tensor codes = torch::randn({4, 6});
  EXPECT_LT(maxAbs(pca.encode(pca.decode(codes)) - codes), 1e-4);
  EXPECT_LT(maxAbs(pca.encode(data) - pca.encode(data.reshape({30, 36}))), 1e-6);
  EXPECT_LT(maxAbs(pca.encode(pca.mean.view({1, 36}))), 1e-5);
}

TEST(PcaModel, FitIsDeterministic) {
  const torch::Tensor data = lowRankData(50, 40, 10, 4);
  const PcaModel a = PcaModel::fit(data, 4), b = PcaModel::fit(data, 4);
  EXPECT_TRUE(torch::equal(a.components, b.components));
  EXPECT_TRUE(torch::equal(a.variances, b.variances));
}

TEST(PcaModel, RejectsBadData) {
  const torch::Tensor data = lowRankData(10, 20, 3, 5);
  EXPECT_THROW(PcaModel::fit(data, 10), std::invalid_argument);  // at most N - 1 components
  EXPECT_THROW(PcaModel::fit(data, 0), std::invalid_argument);
  EXPECT_THROW(PcaModel::fit(data.narrow(0, 0, 1), 1), std::invalid_argument);
  EXPECT_THROW(PcaModel::fit(torch::zeros({10}), 1), std::invalid_argument);
  torch::Tensor withNan = data.clone();
  withNan[3][4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(PcaModel::fit(withNan, 2), std::invalid_argument);
  const PcaModel pca = PcaModel::fit(data, 3);
  EXPECT_THROW(pca.encode(torch::zeros({2, 21})), std::invalid_argument);
  EXPECT_THROW(pca.decode(torch::zeros({2, 4})), std::invalid_argument);
}

}  // namespace
}  // namespace n3dmm
