// The latent Gaussian mixture: EM recovers a known mixture, the validation codes choose its size, and
// draws follow the weights and repeat with the seed.
#include "model/latent/latent_mixture.h"

#include <gtest/gtest.h>

#include <vector>

#include "model/latent/latent_sampling.h"

namespace n3dmm {
namespace {

// Three 4-D Gaussians of weights 0.5, 0.3 and 0.2 with their own means and covariances.
LatentMixture knownMixture() {
  LatentMixture mixture;
  mixture.weights = torch::tensor({0.5, 0.3, 0.2}, torch::kFloat64);
  mixture.means = torch::tensor({0.0, 0.0, 0.0, 0.0, 6.0, 1.0, -2.0, 0.0, -4.0, 5.0, 3.0, 2.0}, torch::kFloat64)
                      .view({3, 4});
  std::vector<torch::Tensor> covariances;
  for (int c = 0; c < 3; ++c) {
    const torch::Tensor a = torch::randn({4, 4}, torch::kFloat64) * 0.5;
    covariances.push_back(torch::matmul(a, a.t()) + (0.2 + 0.3 * c) * torch::eye(4, torch::kFloat64));
  }
  mixture.covariances = torch::stack(covariances);
  return mixture;
}

// The fitted component whose mean is nearest the given one.
int64_t nearestComponent(const LatentMixture& mixture, const torch::Tensor& mean) {
  return (mixture.means.to(torch::kFloat64) - mean).square().sum(1).argmin().item<int64_t>();
}

TEST(LatentMixture, EmRecoversAKnownMixture) {
  torch::manual_seed(11);
  const LatentMixture truth = knownMixture();
  const torch::Tensor codes = mixtureSamples(truth, 6000, 21);
  const LatentMixture fitted = fitGaussianMixture(codes, 3);
  ASSERT_EQ(fitted.components(), 3);
  std::vector<bool> used(3, false);
  for (int64_t c = 0; c < 3; ++c) {
    const int64_t match = nearestComponent(fitted, truth.means[c]);
    EXPECT_FALSE(used[static_cast<size_t>(match)]) << "two true components matched one fitted component";
    used[static_cast<size_t>(match)] = true;
    EXPECT_NEAR(fitted.weights[match].item<double>(), truth.weights[c].item<double>(), 0.02) << "component " << c;
    EXPECT_LT((fitted.means[match] - truth.means[c]).abs().max().item<double>(), 0.1) << "component " << c;
    const double scale = truth.covariances[c].abs().max().item<double>();
    EXPECT_LT((fitted.covariances[match] - truth.covariances[c]).abs().max().item<double>(), 0.1 * scale)
        << "component " << c;
  }
  EXPECT_EQ(mixtureProblem(fitted, 4), "");
  // A better fit than one Gaussian, and close to the truth's own likelihood.
  const double likelihood = meanLogLikelihood(fitted, codes);
  EXPECT_GT(likelihood, meanLogLikelihood(fitGaussianMixture(codes, 1), codes) + 0.5);
  EXPECT_NEAR(likelihood, meanLogLikelihood(truth, codes), 0.01);
}

TEST(LatentMixture, TheValidationCodesChooseTheComponentCount) {
  torch::manual_seed(12);
  const LatentMixture truth = knownMixture();
  const MixtureChoice choice =
      chooseGaussianMixture(mixtureSamples(truth, 3000, 1), mixtureSamples(truth, 1000, 2), {1, 2, 3, 4, 8});
  EXPECT_EQ(choice.mixture.components(), 3) << mixtureChoiceText(choice);
  EXPECT_EQ(choice.criterion, "validation likelihood");
  EXPECT_EQ(choice.scores.size(), 5u);
  // Without validation codes, BIC chooses; too few codes per component rule the larger counts out.
  const MixtureChoice byBic = chooseGaussianMixture(mixtureSamples(truth, 3000, 1), torch::Tensor(), {1, 3, 8});
  EXPECT_EQ(byBic.mixture.components(), 3) << mixtureChoiceText(byBic);
  EXPECT_EQ(byBic.criterion, "BIC");
  const MixtureChoice few = chooseGaussianMixture(mixtureSamples(truth, 50, 1), torch::Tensor(), {1, 3, 8});
  EXPECT_EQ(few.scores.size(), 1u) << "50 codes of 4 dimensions leave room for one component only";
}

TEST(LatentMixture, DrawsFollowTheWeightsAndRepeatWithTheSeed) {
  torch::manual_seed(13);
  const LatentMixture truth = knownMixture();
  const torch::Tensor codes = mixtureSamples(truth, 4000, 5);
  EXPECT_TRUE(torch::equal(codes, mixtureSamples(truth, 4000, 5)));
  EXPECT_FALSE(torch::equal(codes, mixtureSamples(truth, 4000, 6)));
  EXPECT_EQ(codes.scalar_type(), torch::kFloat32);
  // Each draw lies by far nearest its component's mean: count them.
  const torch::Tensor nearest = torch::cdist(codes.to(torch::kFloat64), truth.means).argmin(1);
  for (int64_t c = 0; c < 3; ++c) {
    const double share = (nearest == c).sum().item<double>() / 4000.0;
    EXPECT_NEAR(share, truth.weights[c].item<double>(), 0.03) << "component " << c;
  }
  // Truncation scales each draw's offset from its component's mean: the same seed picks the same
  // components and normals, so 2 narrow - full is that mean.
  const torch::Tensor narrow = mixtureSamples(truth, 4000, 5, 0.5);
  const torch::Tensor means = (2 * narrow - codes).to(torch::kFloat64);
  EXPECT_LT(std::get<0>(torch::cdist(means, truth.means).min(1)).max().item<double>(), 1e-4);
}

}  // namespace
}  // namespace n3dmm
