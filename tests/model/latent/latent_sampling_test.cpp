#include "model/latent/latent_sampling.h"

#include <gtest/gtest.h>

namespace n3dmm {
namespace {

torch::Tensor sampleCovariance(const torch::Tensor& x) {
  const torch::Tensor centred = x.to(torch::kFloat64) - x.to(torch::kFloat64).mean(0);
  return torch::matmul(centred.t(), centred) / static_cast<double>(x.size(0) - 1);
}

TEST(LatentSamplingTest, GaussianSamplesHaveTheGivenMeanAndCovarianceAndAreSeeded) {
  const torch::Tensor mean = torch::tensor({1.0, -2.0, 3.0}, torch::kFloat64);
  const torch::Tensor covariance =
      torch::tensor({4.0, 1.2, 0.0, 1.2, 1.0, 0.3, 0.0, 0.3, 0.5}, torch::kFloat64).view({3, 3});
  const torch::Tensor z = gaussianSamples(mean, covariance, 40000, 5);
  ASSERT_EQ(z.sizes(), (std::vector<int64_t>{40000, 3}));
  EXPECT_EQ(z.scalar_type(), torch::kFloat32);
  EXPECT_TRUE(torch::allclose(z.to(torch::kFloat64).mean(0), mean, 0, 0.04));
  EXPECT_TRUE(torch::allclose(sampleCovariance(z), covariance, 0, 0.08)) << sampleCovariance(z);
  EXPECT_TRUE(torch::equal(z, gaussianSamples(mean, covariance, 40000, 5)));
  EXPECT_FALSE(torch::equal(z, gaussianSamples(mean, covariance, 40000, 6)));
  // Truncation scales the standard normal draws, so the covariance by its square.
  const torch::Tensor narrow = gaussianSamples(mean, covariance, 40000, 5, 0.5);
  EXPECT_TRUE(torch::allclose(sampleCovariance(narrow), covariance * 0.25, 0, 0.03));
  EXPECT_TRUE(torch::allclose(narrow - mean, (z - mean) * 0.5, 1e-5, 1e-5));
}

TEST(LatentSamplingTest, RankDeficientCovarianceSamplesItsSubspace) {
  // Fewer training codes than dimensions give a singular covariance: samples must stay on its range.
  const torch::Tensor direction = torch::tensor({0.6, 0.0, 0.8}, torch::kFloat64);
  const torch::Tensor covariance = 2.0 * torch::outer(direction, direction);
  const torch::Tensor z = gaussianSamples(torch::zeros({3}), covariance, 5000, 1).to(torch::kFloat64);
  const torch::Tensor along = torch::matmul(z, direction);
  EXPECT_LT((z - torch::outer(along, direction)).abs().max().item<double>(), 1e-5);
  EXPECT_NEAR(along.var().item<double>(), 2.0, 0.15);
}

TEST(LatentSamplingTest, BadStatisticsAreRejectedNamingTheField) {
  try {
    gaussianSamples(torch::zeros({3}), torch::eye(4), 1, 1);
    FAIL() << "expected a shape error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("latent covariance: expected shape (3, 3)"), std::string::npos)
        << error.what();
  }
  EXPECT_THROW(gaussianSamples(torch::full({2}, NAN), torch::eye(2), 1, 1), std::runtime_error);
  EXPECT_THROW(gaussianSamples(torch::zeros({2}), -torch::eye(2), 1, 1), std::runtime_error);
  EXPECT_THROW(standardNormals(2, 2, 1, 0.0), std::invalid_argument);
}

TEST(LatentSamplingTest, PcaSamplesFollowEachComponentsVariance) {
  // Data with three strong directions of known spread in 12 dimensions.
  torch::manual_seed(2);
  const torch::Tensor basis =
      std::get<0>(torch::linalg_qr(torch::randn({12, 3}))).t();  // [3, 12] orthonormal
  const torch::Tensor data =
      torch::matmul(torch::randn({400, 3}) * torch::tensor({3.0f, 2.0f, 1.0f}), basis) + 5.0f +
      0.01f * torch::randn({400, 12});
  const PcaModel pca = PcaModel::fit(data, 3);
  const torch::Tensor samples = pcaSamples(pca, 20000, 9);
  ASSERT_EQ(samples.sizes(), (std::vector<int64_t>{20000, 12}));
  EXPECT_TRUE(torch::allclose(samples.mean(0), pca.mean, 0, 0.06));
  const torch::Tensor codes = pca.encode(samples);
  const torch::Tensor variances = codes.to(torch::kFloat64).var(0);
  EXPECT_TRUE(torch::allclose(variances, pca.variances.to(torch::kFloat64), 0.05, 0)) << variances;
  // Nothing outside the components' span.
  EXPECT_LT((pca.decode(codes) - samples).abs().max().item<double>(), 1e-3);
}

}  // namespace
}  // namespace n3dmm
