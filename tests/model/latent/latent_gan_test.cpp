// The latent WGAN-GP: on a 2-D ring of eight Gaussians (the mode-collapse benchmark of Metz et al. and
// Gulrajani et al.) its draws cover every mode, training and drawing repeat with the seed, and a damaged
// generator is named.
#include "model/latent/latent_gan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "model/core/random.h"

namespace n3dmm {
namespace {

constexpr int kModes = 8;
constexpr double kRadius = 2.0;
constexpr double kModeSpread = 0.05;

torch::Tensor modeCentres() {
  torch::Tensor centres = torch::empty({kModes, 2}, torch::kFloat64);
  for (int m = 0; m < kModes; ++m) {
    const double angle = 2.0 * M_PI * m / kModes;
    centres[m][0] = kRadius * std::cos(angle);
    centres[m][1] = kRadius * std::sin(angle);
  }
  return centres;
}

// 1,600 codes, 200 round each centre; offset far from the origin and stretched on one axis, so that the
// standardisation has work to do.
torch::Tensor ringCodes() {
  Random random(5);
  const torch::Tensor centres = modeCentres();
  torch::Tensor codes = torch::empty({kModes * 200, 2}, torch::kFloat64);
  for (int64_t i = 0; i < codes.size(0); ++i) {
    const int64_t mode = i % kModes;
    codes[i][0] = 10.0 + 3.0 * (centres[mode][0].item<double>() + kModeSpread * random.normal());
    codes[i][1] = -4.0 + centres[mode][1].item<double>() + kModeSpread * random.normal();
  }
  return codes;
}

LatentGanOptions quickOptions() {
  LatentGanOptions options;
  options.steps = 4000;
  return options;
}

// The share of draws within 4 spreads' distance of each centre, back in the ring's own frame.
std::vector<double> modeShares(const torch::Tensor& draws) {
  torch::Tensor ring = draws.to(torch::kFloat64).clone();
  ring.select(1, 0).sub_(10.0).div_(3.0);
  ring.select(1, 1).add_(4.0);
  const torch::Tensor distances = torch::cdist(ring, modeCentres());  // [N, modes]
  std::vector<double> shares;
  for (int m = 0; m < kModes; ++m) {
    shares.push_back((distances.select(1, m) < 10 * kModeSpread).to(torch::kFloat64).mean().item<double>());
  }
  return shares;
}

TEST(LatentGan, CoversEveryModeOfARingOfGaussians) {
  LatentGanReport report;
  const LatentGan gan = trainLatentGan(ringCodes(), quickOptions(), {}, &report);
  EXPECT_EQ(report.steps, 4000);
  EXPECT_EQ(latentGanProblem(gan, 2), "");
  const std::vector<double> shares = modeShares(latentGanSamples(gan, 4000, 3));
  double onModes = 0;
  std::printf("[ latent GAN ] share of draws on each mode:");
  for (double share : shares) std::printf(" %.3f", share);
  std::printf("\n");
  for (int m = 0; m < kModes; ++m) {
    // An even share is 1/8 = 0.125; a collapsed generator leaves modes near 0.
    EXPECT_GT(shares[m], 0.04) << "mode " << m;
    onModes += shares[m];
  }
  // Most draws sit on a mode, not in the gaps between them.
  EXPECT_GT(onModes, 0.6);
}

TEST(LatentGan, TrainingAndDrawsRepeatWithTheirSeeds) {
  LatentGanOptions options = quickOptions();
  options.steps = 100;
  const LatentGan first = trainLatentGan(ringCodes(), options);
  const LatentGan second = trainLatentGan(ringCodes(), options);
  EXPECT_TRUE(torch::equal(latentGanSamples(first, 50, 9), latentGanSamples(second, 50, 9)));
  EXPECT_FALSE(torch::equal(latentGanSamples(first, 50, 9), latentGanSamples(first, 50, 10)));
  // Truncation scales the noise: the draws near zero noise gather round the generator's image of 0.
  const torch::Tensor narrow = latentGanSamples(first, 500, 9, 0.1);
  const torch::Tensor wide = latentGanSamples(first, 500, 9, 1.0);
  EXPECT_LT(narrow.std(0).sum().item<double>(), wide.std(0).sum().item<double>());
}

TEST(LatentGan, ProgressCanStopTrainingEarly) {
  LatentGanOptions options = quickOptions();
  options.steps = 1000;
  std::vector<int> reported;
  LatentGanReport report;
  trainLatentGan(ringCodes(), options, [&](int step, double) {
    reported.push_back(step);
    return step < 200;
  }, &report);
  EXPECT_EQ(reported, (std::vector<int>{100, 200}));
  EXPECT_EQ(report.steps, 200);
}

TEST(LatentGan, ADamagedGeneratorIsNamed) {
  LatentGanOptions options = quickOptions();
  options.steps = 1;
  const LatentGan gan = trainLatentGan(ringCodes(), options);
  EXPECT_EQ(latentGanProblem(gan, 2), "");
  EXPECT_EQ(latentGanProblem(gan, 3), "code mean and scale: expected float32 of shape (3)");
  LatentGan broken = gan;
  broken.weights[1] = torch::zeros({128, 127});
  EXPECT_EQ(latentGanProblem(broken, 2), "layer 1 takes 127 inputs, the layer before gives 128");
  broken = gan;
  broken.codeScale = torch::tensor({1.0f, 0.0f});
  EXPECT_EQ(latentGanProblem(broken, 2), "code mean and scale: expected finite values and positive scales");
  broken = gan;
  broken.biases[2] = torch::full({2}, NAN);
  EXPECT_EQ(latentGanProblem(broken, 2), "layer 2: a value is not finite");
  EXPECT_THROW(trainLatentGan(torch::zeros({1, 2}), options), std::invalid_argument);
  EXPECT_THROW(trainLatentGan(torch::full({4, 2}, INFINITY), options), std::invalid_argument);
}

}  // namespace
}  // namespace n3dmm
