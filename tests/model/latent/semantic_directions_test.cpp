#include "model/latent/semantic_directions.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "model/core/random.h"
#include "model/data/synthetic_dataset.h"
#include "model/data/synthetic_heads.h"
#include "model/geometry/hierarchy_spirals.h"
#include "model/nn/pca.h"
#include "model/format/checkpoint.h"
#include "model/inference/morphable_model.h"
#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

// Codes that are an exact linear function of the attributes plus noise of the given size.
struct LinearData {
  int d = 0;
  size_t count = 0;
  std::vector<std::string> names;
  std::vector<float> attributes;          // count x names.size()
  std::vector<std::vector<float>> truth;  // per attribute: d
  std::vector<float> codes;               // count x d
};

LinearData linearData(size_t count, int d, double noise, uint64_t seed) {
  Random random(seed);
  LinearData data;
  data.d = d;
  data.count = count;
  data.names = {"jaw_open_deg", "nose_length_mm", "smile"};
  const size_t k = data.names.size();
  for (size_t j = 0; j < k; ++j) {
    std::vector<float> direction(static_cast<size_t>(d));
    for (float& value : direction)
      value = static_cast<float>(random.normal() / (1.0 + static_cast<double>(j)));
    data.truth.push_back(direction);
  }
  std::vector<float> offset(static_cast<size_t>(d));
  for (float& value : offset) value = static_cast<float>(random.normal());
  for (size_t s = 0; s < count; ++s) {
    // Different ranges and distributions: uniform degrees, normal millimetres, three levels.
    const float attributes[3] = {static_cast<float>(random.uniform(0, 25)),
                                 static_cast<float>(3 * random.normal()),
                                 static_cast<float>(random.below(3)) - 1.0f};
    data.attributes.insert(data.attributes.end(), attributes, attributes + 3);
    for (int i = 0; i < d; ++i) {
      double value = offset[static_cast<size_t>(i)] + noise * random.normal();
      for (size_t j = 0; j < k; ++j) value += attributes[j] * data.truth[j][static_cast<size_t>(i)];
      data.codes.push_back(static_cast<float>(value));
    }
  }
  return data;
}

double relativeError(const std::vector<float>& found, const std::vector<float>& expected) {
  double difference = 0, norm = 0;
  for (size_t i = 0; i < expected.size(); ++i) {
    difference += std::pow(static_cast<double>(found.at(i)) - expected[i], 2);
    norm += std::pow(static_cast<double>(expected[i]), 2);
  }
  return std::sqrt(difference / norm);
}

TEST(SemanticDirections, RecoverTheDirectionsOfLinearCodes) {
  const LinearData data = linearData(600, 8, 0.01, 3);
  const std::vector<SemanticDirection> directions =
      fitSemanticDirections(data.codes.data(), data.count, data.d, data.attributes.data(), data.names);
  ASSERT_EQ(directions.size(), 3u);
  for (size_t j = 0; j < 3; ++j) {
    SCOPED_TRACE(data.names[j]);
    EXPECT_EQ(directions[j].name, data.names[j]);
    ASSERT_EQ(directions[j].direction.size(), 8u);
    EXPECT_LT(relativeError(directions[j].direction, data.truth[j]), 5e-3);
    double sum = 0;
    float low = std::numeric_limits<float>::max(), high = std::numeric_limits<float>::lowest();
    for (size_t s = 0; s < data.count; ++s) {
      const float value = data.attributes[s * 3 + j];
      sum += value;
      low = std::min(low, value);
      high = std::max(high, value);
    }
    EXPECT_NEAR(directions[j].mean, sum / static_cast<double>(data.count), 1e-4);
    EXPECT_EQ(directions[j].low, low);
    EXPECT_EQ(directions[j].high, high);
    // The codes are a nearly noise-free function of the attributes, so each attribute is predictable.
    EXPECT_GT(directions[j].r2, 0.99f);
    EXPECT_LE(directions[j].r2, 1.0f);
  }
  // Every training code reads back its own attributes, to the codes' noise.
  for (size_t s = 0; s < data.count; ++s) {
    const std::vector<float> code(data.codes.begin() + static_cast<std::ptrdiff_t>(s * 8),
                                  data.codes.begin() + static_cast<std::ptrdiff_t>((s + 1) * 8));
    for (size_t j = 0; j < 3; ++j) {
      const float span = directions[j].high - directions[j].low;
      ASSERT_NEAR(readAttribute(code, directions[j]), data.attributes[s * 3 + j], 3e-2 * span)
          << "code " << s << ", " << data.names[j];
    }
  }
  // Setting one attribute moves the code until it reads that value, and leaves the others where they were.
  const std::vector<float> code(data.codes.begin(), data.codes.begin() + 8);
  const std::vector<float> moved = withAttribute(code, directions[0], 20.0f);
  EXPECT_NEAR(readAttribute(moved, directions[0]), 20.0f, 1e-3);
  for (size_t j = 1; j < 3; ++j) {
    const float span = directions[j].high - directions[j].low;
    EXPECT_NEAR(readAttribute(moved, directions[j]), readAttribute(code, directions[j]), 1e-2 * span)
        << data.names[j];
  }
  EXPECT_THROW(withAttribute(std::vector<float>(7), directions[0], 1.0f), std::runtime_error);
  EXPECT_THROW(readAttribute(std::vector<float>(9), directions[0]), std::runtime_error);
}

TEST(SemanticDirections, AWeaklyDeterminedAttributeStillReadsTheValueItIsSetTo) {
  // Codes of pure noise: the attribute's direction and its readout barely agree (gain far below 1), and the
  // code moves along the readout instead, by a finite step.
  Random random(21);
  const size_t count = 400;
  std::vector<float> codes, attribute;
  for (size_t s = 0; s < count; ++s) {
    for (int i = 0; i < 6; ++i) codes.push_back(static_cast<float>(random.normal()));
    attribute.push_back(static_cast<float>(random.uniform(0, 10)));
  }
  const std::vector<SemanticDirection> directions =
      fitSemanticDirections(codes.data(), count, 6, attribute.data(), {"unrelated"});
  ASSERT_EQ(directions.size(), 1u);
  double gain = 0;
  for (int i = 0; i < 6; ++i) gain += directions[0].readout[i] * directions[0].direction[i];
  EXPECT_LT(gain, kMinimumReadoutGain);
  const std::vector<float> start(6, 0.0f);
  const std::vector<float> moved = withAttribute(start, directions[0], 9.0f);
  EXPECT_NEAR(readAttribute(moved, directions[0]), 9.0f, 1e-3);
  for (float value : moved) EXPECT_TRUE(std::isfinite(value));
}

TEST(SemanticDirections, AttributesThatExplainNothingScoreLowAndNoiseFreeOnesScoreOne) {
  // One attribute, no noise: the codes lie on the line, r2 is 1.
  LinearData data = linearData(200, 5, 0.0, 4);
  std::vector<float> only;
  std::vector<float> codes;
  for (size_t s = 0; s < data.count; ++s) {
    only.push_back(data.attributes[s * 3]);
    for (int i = 0; i < 5; ++i) codes.push_back(1.0f + only.back() * data.truth[0][static_cast<size_t>(i)]);
  }
  const auto exact = fitSemanticDirections(codes.data(), data.count, 5, only.data(), {"a"});
  ASSERT_EQ(exact.size(), 1u);
  EXPECT_NEAR(exact[0].r2, 1.0f, 1e-5);
  EXPECT_LT(relativeError(exact[0].direction, data.truth[0]), 2e-3);  // the ridge shrinks by about 1e-3

  // An independent random attribute: a tiny direction that explains almost nothing.
  Random random(9);
  std::vector<float> unrelated;
  for (size_t s = 0; s < data.count; ++s) unrelated.push_back(static_cast<float>(random.normal()));
  const auto none = fitSemanticDirections(codes.data(), data.count, 5, unrelated.data(), {"noise"});
  ASSERT_EQ(none.size(), 1u);
  EXPECT_LT(none[0].r2, 0.1f);
}

TEST(SemanticDirections, ConstantAttributesAreSkippedAndCollinearOnesStayBounded) {
  const LinearData data = linearData(400, 6, 0.01, 5);
  // Columns: constant, jaw, jaw again (collinear), nose.
  std::vector<float> attributes;
  for (size_t s = 0; s < data.count; ++s) {
    const float jaw = data.attributes[s * 3], nose = data.attributes[s * 3 + 1];
    attributes.insert(attributes.end(), {7.5f, jaw, 2.0f * jaw, nose});
  }
  std::vector<float> codes;
  for (size_t s = 0; s < data.count; ++s) {
    for (int i = 0; i < 6; ++i) {
      const auto index = static_cast<size_t>(i);
      codes.push_back(data.attributes[s * 3] * data.truth[0][index] +
                      data.attributes[s * 3 + 1] * data.truth[1][index]);
    }
  }
  const auto directions = fitSemanticDirections(codes.data(), data.count, 6, attributes.data(),
                                                {"constant", "jaw", "jaw2", "nose"});
  ASSERT_EQ(directions.size(), 3u);
  EXPECT_EQ(directions[0].name, "jaw");
  EXPECT_EQ(directions[1].name, "jaw2");
  EXPECT_EQ(directions[2].name, "nose");
  // The collinear pair shares the effect: together it is the true direction, and neither blows up.
  std::vector<float> combined(6);
  for (size_t i = 0; i < 6; ++i) {
    combined[i] = directions[0].direction[i] + 2.0f * directions[1].direction[i];
    EXPECT_LT(std::abs(directions[0].direction[i]), 2 * std::abs(data.truth[0][i]) + 1e-3);
  }
  EXPECT_LT(relativeError(combined, data.truth[0]), 5e-3);
  EXPECT_LT(relativeError(directions[2].direction, data.truth[1]), 5e-3);

  // Every attribute constant: nothing to offer.
  const std::vector<float> constant(data.count, 1.0f);
  EXPECT_TRUE(fitSemanticDirections(codes.data(), data.count, 6, constant.data(), {"c"}).empty());
  EXPECT_TRUE(fitSemanticDirections(codes.data(), data.count, 6, nullptr, {}).empty());
}

TEST(SemanticDirections, BadInputIsRefusedByName) {
  const std::vector<float> codes{0, 1, 2, 3, 4, 5}, attributes{0, 1, 2};
  const auto errorOf = [&](const std::function<void()>& action) -> std::string {
    try {
      action();
    } catch (const std::runtime_error& error) {
      return error.what();
    }
    return "";
  };
  EXPECT_EQ(errorOf([&] { fitSemanticDirections(codes.data(), 1, 2, attributes.data(), {"a"}); }),
            "semantic directions: expected at least 2 codes, found 1");
  EXPECT_EQ(errorOf([&] { fitSemanticDirections(codes.data(), 3, 0, attributes.data(), {"a"}); }),
            "semantic directions: latent size 0, expected >= 1");
  EXPECT_EQ(errorOf([&] { fitSemanticDirections(codes.data(), 3, 1, attributes.data(), {""}); }),
            "semantic directions: attribute 0 has an empty name");
  EXPECT_EQ(errorOf([&] {
              fitSemanticDirections(codes.data(), 3, 1, codes.data(), {"a", "a"});
            }),
            "semantic directions: attribute name 'a' appears twice");
  std::vector<float> bad = attributes;
  bad[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(errorOf([&] { fitSemanticDirections(codes.data(), 3, 2, bad.data(), {"jaw"}); }),
            "semantic directions: attribute 'jaw' of code 2 is not finite");
  std::vector<float> badCodes = codes;
  badCodes[3] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(errorOf([&] { fitSemanticDirections(badCodes.data(), 3, 2, attributes.data(), {"jaw"}); }),
            "semantic directions: code 1, value 1 is not finite");
}

// The smallest valid checkpoint: a grid template, one pooling level and placeholder weights.
Checkpoint smallCheckpoint(int latentSize) {
  Checkpoint checkpoint;
  checkpoint.templateMesh = testing::gridMesh(4, 4);
  checkpoint.hierarchy = buildMeshHierarchy(checkpoint.templateMesh, {2});
  checkpoint.spirals = buildHierarchySpirals(checkpoint.hierarchy, {});
  MeshSet one;
  one.positions = checkpoint.templateMesh.positions;
  one.count = 1;
  checkpoint.normalisation = Normalisation::fit(one, checkpoint.templateMesh.vertexCount());
  AutoencoderPart part;
  part.architecture.preset = "custom";
  part.architecture.factors = {2};
  part.architecture.encoderFilters = {2};
  part.architecture.decoderFilters = {2, 2};
  part.architecture.hops = {1, 1};
  part.architecture.dilation = {1, 1};
  part.architecture.latentSize = latentSize;
  part.weights = {{"placeholder", torch::zeros({1})}};
  part.latentStatistics.mean = torch::zeros({latentSize});
  part.latentStatistics.covariance = torch::eye(latentSize);
  checkpoint.autoencoder = std::move(part);
  return checkpoint;
}

TEST(SemanticDirections, FittedDirectionsSurviveACheckpointBitForBit) {
  const LinearData data = linearData(100, 4, 0.1, 6);
  Checkpoint checkpoint = smallCheckpoint(4);
  checkpoint.autoencoder->semanticDirections =
      fitSemanticDirections(data.codes.data(), data.count, data.d, data.attributes.data(), data.names);
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "n3dmm_semantic_directions.n3dmm";
  saveCheckpoint(path, checkpoint);
  const Checkpoint loaded = loadCheckpoint(path);
  std::filesystem::remove(path);
  const auto& before = checkpoint.autoencoder->semanticDirections;
  const auto& after = loaded.autoencoder->semanticDirections;
  ASSERT_EQ(after.size(), before.size());
  for (size_t k = 0; k < before.size(); ++k) {
    EXPECT_EQ(after[k].name, before[k].name);
    EXPECT_EQ(after[k].direction, before[k].direction);
    EXPECT_EQ(after[k].mean, before[k].mean);
    EXPECT_EQ(after[k].low, before[k].low);
    EXPECT_EQ(after[k].high, before[k].high);
    EXPECT_EQ(after[k].r2, before[k].r2);
  }
}

TEST(SemanticDirections, JawDirectionFittedOnSyntheticHeadsOpensTheJaw) {
  const auto start = std::chrono::steady_clock::now();
  SyntheticDatasetOptions options;
  options.subjects = 3;
  options.framesPerSequence = 10;
  options.seed = 12;
  const Dataset dataset = generateSyntheticDataset(options);
  const size_t count = dataset.train.count;
  const auto dimension = static_cast<int64_t>(dataset.vertexCount() * 3);
  // PCA codes stand in for a trained encoder's: a linear latent space fitted on the same meshes.
  const torch::Tensor meshes = torch::from_blob(const_cast<float*>(dataset.train.positions.data()),
                                                {static_cast<int64_t>(count), dimension});
  const int latentSize = 40;
  const PcaModel pca = PcaModel::fit(meshes, latentSize);
  const torch::Tensor codes = pca.encode(meshes).contiguous();
  const std::vector<SemanticDirection> directions = fitSemanticDirections(
      codes.data_ptr<float>(), count, latentSize, dataset.train.attributes.data(), dataset.attributeNames);
  ASSERT_FALSE(directions.empty());

  const SemanticDirection* jaw = nullptr;
  for (const SemanticDirection& direction : directions) {
    if (direction.name == "jaw_open_deg") jaw = &direction;
  }
  ASSERT_NE(jaw, nullptr);
  EXPECT_NEAR(jaw->low, 0.0f, 1e-6);
  EXPECT_GT(jaw->high, 20.0f);
  EXPECT_GT(jaw->r2, 0.5f);

  // From the mean face (code zero), +10 degrees along the direction.
  const std::vector<float> rest(static_cast<size_t>(latentSize), 0.0f);
  const std::vector<float> open = withAttribute(rest, *jaw, readAttribute(rest, *jaw) + 10.0f);
  const torch::Tensor decoded =
      pca.decode(torch::stack({torch::tensor(rest), torch::tensor(open)})).contiguous();
  const float* before = decoded[0].data_ptr<float>();
  const float* after = decoded[1].data_ptr<float>();
  const SyntheticHeadModel model;
  const HeadTemplate& face = model.headTemplate();
  const auto displacement = [&](int32_t vertex) {
    return Vec3d{after[3 * vertex] - before[3 * vertex], after[3 * vertex + 1] - before[3 * vertex + 1],
                 after[3 * vertex + 2] - before[3 * vertex + 2]};
  };
  // The generator's own +10 degrees on the neutral face, for scale.
  std::vector<float> parameters = model.neutralParameters();
  std::vector<float> neutral(dataset.vertexCount() * 3), opened(neutral.size());
  model.generate(parameters.data(), neutral.data());
  parameters[model.parameterIndex("jaw_open_deg")] = 10.0f;
  model.generate(parameters.data(), opened.data());
  const double trueDrop = neutral[3 * face.chinVertex + 1] - opened[3 * face.chinVertex + 1];

  const Vec3d chin = displacement(face.chinVertex);
  const Vec3d forehead = displacement(face.foreheadVertex);
  std::printf(
      "[ semantic ] jaw_open_deg r2 %.3f; +10 deg: chin dy %.2f mm (generator %.2f mm), forehead %.2f mm; "
      "%.2f s\n",
      jaw->r2, chin.y, -trueDrop, length(forehead),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  ASSERT_GT(trueDrop, 3.0);
  EXPECT_LT(chin.y, -0.6 * trueDrop);
  EXPECT_GT(chin.y, -1.5 * trueDrop);
  EXPECT_LT(length(forehead), 0.2 * trueDrop);
}

TEST(SemanticDirections, EveryTestHeadOfTheDefaultDataReadsBackInsideItsRecordedRange) {
  // The bundled model's directions were fitted on the default data's training codes; its 576 test heads
  // (every 10th frame) are generated here from the same seed, encoded, and read back as the attribute sliders
  // show them.
  const auto start = std::chrono::steady_clock::now();
  const Checkpoint bundled =
      loadCheckpoint(std::string(N3DMM_SOURCE_DIR) + "/resources/default-face-model.n3dmm");
  const std::vector<SemanticDirection>& directions = bundled.autoencoder->semanticDirections;
  ASSERT_FALSE(directions.empty());
  const Dataset dataset = generateSyntheticDataset(SyntheticDatasetOptions());
  ASSERT_EQ(dataset.test.count, 576u);
  MorphableModel model(bundled);
  const std::vector<float> codes = model.encode(dataset.test.positions.data(), dataset.test.count);
  const auto d = static_cast<size_t>(model.latentSize());
  const size_t names = dataset.attributeNames.size();
  for (const SemanticDirection& direction : directions) {
    SCOPED_TRACE(direction.name);
    const auto column = static_cast<size_t>(
        std::find(dataset.attributeNames.begin(), dataset.attributeNames.end(), direction.name) -
        dataset.attributeNames.begin());
    ASSERT_LT(column, names);
    const float span = direction.high - direction.low;
    double absoluteError = 0, worstOutside = 0;
    for (size_t s = 0; s < dataset.test.count; ++s) {
      const std::vector<float> code(codes.begin() + static_cast<std::ptrdiff_t>(s * d),
                                    codes.begin() + static_cast<std::ptrdiff_t>((s + 1) * d));
      const float readout = readAttribute(code, direction);
      const float recorded = dataset.test.attributes[s * names + column];
      absoluteError += std::fabs(readout - recorded);
      worstOutside =
          std::max<double>(worstOutside, std::max(direction.low - readout, readout - direction.high));
    }
    const double meanError = absoluteError / static_cast<double>(dataset.test.count);
    // Inside the slider's reach, which is the training range and a margin for prediction at its edges; and
    // close to the recorded value, the closer the better the codes determine the attribute.
    EXPECT_LE(worstOutside, kAttributeSliderMargin * span);
    EXPECT_LT(meanError, (direction.r2 >= 0.9f ? 0.08 : 0.3) * span);
    std::printf(
        "[ readout ] %-24s r2 %.3f  range %8.3f .. %8.3f  mean |error| %7.3f (%5.1f%% of range), "
        "furthest outside %6.1f%% of range\n",
        direction.name.c_str(), direction.r2, direction.low, direction.high, meanError,
        100 * meanError / span, 100 * worstOutside / span);
  }
  std::printf("[ readout ] %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace
}  // namespace n3dmm
