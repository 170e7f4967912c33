// Latent walk codes (interpolation and one-slider sweeps), their decoding into morph walks, and the
// per-vertex reconstruction heatmap, on the bundled default model.
#include "model/io/latent_walk.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "model/io/reconstruction_heatmap.h"

namespace n3dmm {
namespace {

namespace fs = std::filesystem;

MorphableModel& defaultModel() {
  static MorphableModel model =
      MorphableModel::load(fs::path(N3DMM_SOURCE_DIR) / "resources" / "default-face-model.n3dmm");
  return model;
}

const LatentGaussian& defaultGaussian() {
  static const LatentGaussian gaussian =
      LatentGaussian::fromStatistics(defaultModel().checkpoint().autoencoder->latentStatistics);
  return gaussian;
}

std::string errorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

TEST(LatentWalk, InterpolationHitsBothEndsExactlyAndStepsEvenly) {
  const std::vector<float> a = {0.1f, -2.0f, 3.3f}, b = {1.7f, 0.25f, -0.9f};
  const std::vector<std::vector<float>> codes = interpolationWalkCodes(a, b, 5);
  ASSERT_EQ(codes.size(), 5u);
  EXPECT_EQ(codes.front(), a);
  EXPECT_EQ(codes.back(), b);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_FLOAT_EQ(codes[2][i], 0.5f * (a[i] + b[i]));
  EXPECT_NE(errorOf([&] { interpolationWalkCodes(a, b, 1); }).find("at least 2 steps"), std::string::npos);
  EXPECT_NE(errorOf([&] { interpolationWalkCodes(a, {1.0f}, 3); }), "");
}

TEST(LatentWalk, AxisSweepMovesOnlyItsSliderFromLowToHigh) {
  const LatentGaussian& gaussian = defaultGaussian();
  const std::vector<std::vector<float>> codes = sweepWalkCodes(gaussian, SweepBasis::Axes, 3, -3.0f, 3.0f, 7);
  ASSERT_EQ(codes.size(), 7u);
  for (size_t k = 0; k < codes.size(); ++k) {
    const std::vector<float> sigmas = gaussian.axisSigmasFromCode(codes[k]);
    for (size_t i = 0; i < sigmas.size(); ++i) {
      EXPECT_NEAR(sigmas[i], i == 3 ? -3.0f + static_cast<float>(k) : 0.0f, 1e-4f) << k << " " << i;
    }
  }
}

TEST(LatentWalk, PrincipalSweepAroundACentreKeepsTheOtherSliders) {
  const LatentGaussian& gaussian = defaultGaussian();
  MorphableModel& model = defaultModel();
  const std::vector<float> centre = model.encode(model.checkpoint().sampleMeshes.mesh(2, model.vertexCount()), 1);
  const std::vector<float> before = gaussian.principalSigmasFromCode(centre);
  const std::vector<std::vector<float>> codes = sweepWalkCodes(gaussian, SweepBasis::Principal, 0, 2.0f, -2.0f, 3, centre);
  for (size_t k = 0; k < codes.size(); ++k) {
    const std::vector<float> sigmas = gaussian.principalSigmasFromCode(codes[k]);
    for (size_t i = 0; i < sigmas.size(); ++i) {
      EXPECT_NEAR(sigmas[i], i == 0 ? 2.0f - 2.0f * static_cast<float>(k) : before[i], 1e-3f) << k << " " << i;
    }
  }
  EXPECT_NE(errorOf([&] { sweepWalkCodes(gaussian, SweepBasis::Axes, 16, -1, 1, 3); }).find("[0, 16)"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { sweepWalkCodes(gaussian, SweepBasis::Axes, 0, 1, 1, 3); }).find("different"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { sweepWalkCodes(gaussian, SweepBasis::Axes, 0, -1, 1, 3, {1.0f}); }).find("centre"),
            std::string::npos);
}

TEST(LatentWalk, DecodeWalkMatchesDecodingEachCodeAlone) {
  MorphableModel& model = defaultModel();
  const std::vector<std::vector<float>> codes = sweepWalkCodes(defaultGaussian(), SweepBasis::Axes, 1, -2, 2, 4);
  const MorphWalk walk = decodeWalk(model, codes, {"a", "b", "c", "d"});
  ASSERT_EQ(walk.frames.size(), 4u);
  EXPECT_EQ(walk.triangles, model.checkpoint().templateMesh.triangles);
  EXPECT_EQ(walk.frameNames, (std::vector<std::string>{"a", "b", "c", "d"}));
  for (size_t k = 0; k < codes.size(); ++k) {
    const std::vector<float> alone = model.decode(codes[k].data(), 1);
    ASSERT_EQ(walk.frames[k].size(), alone.size());
    for (size_t i = 0; i < alone.size(); i += 37) EXPECT_NEAR(walk.frames[k][i], alone[i], 1e-4f) << k << " " << i;
  }
  EXPECT_EQ(decodeWalk(model, codes).frameNames[3], "frame 3");
  EXPECT_NE(errorOf([&] { decodeWalk(model, {{1.0f, 2.0f}}); }).find("expected 16 values"), std::string::npos);
  EXPECT_NE(errorOf([&] { decodeWalk(model, codes, {"a"}); }).find("frame names"), std::string::npos);
}

TEST(ReconstructionHeatmap, ErrorsAreTheEuclideanDistancesToTheNetworksReconstruction) {
  MorphableModel& model = defaultModel();
  const size_t v = model.vertexCount();
  const float* truth = model.checkpoint().sampleMeshes.mesh(4, v);
  const ReconstructionHeatmap heatmap = reconstructionHeatmap(model, truth);
  ASSERT_EQ(heatmap.code.size(), 16u);
  ASSERT_EQ(heatmap.reconstruction.size(), v * 3);
  ASSERT_EQ(heatmap.errors.size(), v);
  const std::vector<float> expected = model.decode(model.encode(truth, 1).data(), 1);
  double mean = 0;
  for (size_t i = 0; i < v; ++i) {
    const double dx = expected[3 * i] - truth[3 * i], dy = expected[3 * i + 1] - truth[3 * i + 1],
                 dz = expected[3 * i + 2] - truth[3 * i + 2];
    EXPECT_NEAR(heatmap.errors[i], std::sqrt(dx * dx + dy * dy + dz * dz), 1e-4) << i;
    mean += heatmap.errors[i] / static_cast<double>(v);
  }
  // The bundled model reconstructs its test meshes to about half a millimetre.
  EXPECT_GT(mean, 0.05);
  EXPECT_LT(mean, 3.0);
}

}  // namespace
}  // namespace n3dmm
