#include "model/data/synthetic_dataset.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "model/data/expression_sequences.h"
#include "model/data/synthetic_heads.h"
#include "model/nn/pca.h"

namespace n3dmm {
namespace {

SyntheticDatasetOptions small() {
  return SyntheticDatasetOptions().withSubjects(2).withFrames(20).withSeed(7);
}

size_t attributeIndex(const Dataset& dataset, const std::string& name) {
  for (size_t i = 0; i < dataset.attributeNames.size(); ++i) {
    if (dataset.attributeNames[i] == name) return i;
  }
  throw std::runtime_error("no attribute " + name);
}

TEST(SyntheticDataset, InterpolationTestsEveryTenthFrameOfEverySequence) {
  const Dataset dataset = generateSyntheticDataset(small());
  EXPECT_EQ(dataset.train.count + dataset.test.count, 2u * 12 * 20);
  EXPECT_EQ(dataset.test.count, 2u * 12 * 2);  // frames 9 and 19
  ASSERT_EQ(dataset.test.labels.size(), dataset.test.count);
  std::set<std::string> sequences;
  for (const std::string& label : dataset.test.labels) {
    const std::string frame = label.substr(label.rfind('/') + 1);
    EXPECT_TRUE(frame == "frame009" || frame == "frame019") << label;
    sequences.insert(label.substr(0, label.rfind('/')));
  }
  EXPECT_EQ(sequences.size(), 24u);  // every subject's every expression
  for (const std::string& label : dataset.train.labels) {
    EXPECT_EQ(label.find("frame009"), std::string::npos);
  }
  EXPECT_EQ(dataset.train.labels.front(), "subject01/bareteeth/frame000");
  EXPECT_EQ(dataset.train.labels.back(), "subject02/mouth_up/frame018");
  EXPECT_NE(dataset.description.find("interpolation"), std::string::npos);
}

TEST(SyntheticDataset, ExtrapolationHoldsOutOneExpression) {
  const Dataset dataset = generateSyntheticDataset(
      small().withProtocol(SyntheticProtocol::Extrapolation).withHeldOut("mouth_side"));
  EXPECT_EQ(dataset.test.count, 2u * 20);
  for (const std::string& label : dataset.test.labels)
    EXPECT_NE(label.find("/mouth_side/"), std::string::npos) << label;
  for (const std::string& label : dataset.train.labels)
    EXPECT_EQ(label.find("/mouth_side/"), std::string::npos) << label;
  EXPECT_EQ(dataset.train.count, 2u * 11 * 20);
  EXPECT_NE(dataset.description.find("mouth_side held out"), std::string::npos);
}

TEST(SyntheticDataset, BothProtocolsHoldTheSameMeshes) {
  const Dataset a = generateSyntheticDataset(small());
  const Dataset b = generateSyntheticDataset(small().withProtocol(SyntheticProtocol::Extrapolation));
  const size_t stride = a.vertexCount() * 3;
  // subject01/high_smile/frame009 is an interpolation test mesh and an extrapolation test mesh.
  auto find = [](const MeshSet& set, const std::string& label) {
    for (size_t i = 0; i < set.count; ++i) {
      if (set.labels[i] == label) return i;
    }
    throw std::runtime_error("no mesh " + label);
  };
  const size_t i = find(a.test, "subject01/high_smile/frame009"),
               j = find(b.test, "subject01/high_smile/frame009");
  EXPECT_TRUE(std::equal(a.test.positions.begin() + i * stride, a.test.positions.begin() + (i + 1) * stride,
                         b.test.positions.begin() + j * stride));
}

TEST(SyntheticDataset, IsDeterministicAndSubjectsDoNotDependOnHowManyThereAre) {
  const Dataset first = generateSyntheticDataset(small()), second = generateSyntheticDataset(small());
  EXPECT_EQ(first.train.positions, second.train.positions);
  EXPECT_EQ(first.test.attributes, second.test.attributes);
  const Dataset one = generateSyntheticDataset(small().withSubjects(1));
  EXPECT_TRUE(
      std::equal(one.train.positions.begin(), one.train.positions.end(), first.train.positions.begin()));
  const Dataset other = generateSyntheticDataset(small().withSeed(8));
  EXPECT_NE(other.train.positions, first.train.positions);
}

TEST(SyntheticDataset, RecordsNamedIdentityExpressionsAndIntensityPerMesh) {
  const Dataset dataset = generateSyntheticDataset(small());
  const size_t count = dataset.attributeNames.size();
  ASSERT_EQ(dataset.train.attributes.size(), dataset.train.count * count);
  EXPECT_EQ(dataset.attributeNames.back(), "expression_intensity");
  for (const char* name : {"jaw_open_deg", "gaze_yaw_deg", "blink_left", "nose_length_mm", "ear_size_mm"}) {
    EXPECT_NO_THROW(attributeIndex(dataset, name)) << name;
  }
  for (const std::string& name : dataset.attributeNames)
    EXPECT_EQ(name.find("shape_"), std::string::npos) << name;
  // mouth_open's apex opens the jaw; frame 0 is neutral.
  const size_t jaw = attributeIndex(dataset, "jaw_open_deg"),
               intensity = attributeIndex(dataset, "expression_intensity");
  float widest = 0;
  for (size_t i = 0; i < dataset.train.count; ++i) {
    const float* row = dataset.train.attributes.data() + i * count;
    if (dataset.train.labels[i].find("/mouth_open/") != std::string::npos)
      widest = std::max(widest, row[jaw]);
    if (dataset.train.labels[i].find("frame000") != std::string::npos) {
      EXPECT_EQ(row[jaw], 0.0f);
      EXPECT_EQ(row[intensity], 0.0f);
    }
  }
  EXPECT_GT(widest, 15);
}

TEST(SyntheticDataset, SequencesStartAndEndNeutralAndPeakInBetween) {
  const SyntheticHeadModel model;
  Random random(3);
  const SubjectStyle style = sampleSubjectStyle(random, model.styleFieldCount());
  for (size_t kind = 0; kind < kExpressionKindCount; ++kind) {
    const ExpressionSequence sequence = expressionSequence(model, kind, style, 25, random);
    ASSERT_EQ(sequence.actions.size(), 25u);
    for (float value : sequence.actions.front()) EXPECT_EQ(value, 0.0f) << expressionKindNames()[kind];
    for (float value : sequence.actions.back()) EXPECT_EQ(value, 0.0f) << expressionKindNames()[kind];
    const float peak = *std::max_element(sequence.intensity.begin(), sequence.intensity.end());
    EXPECT_GT(peak, 0.6f) << expressionKindNames()[kind];
    EXPECT_EQ(sequence.intensity.front(), 0.0f);
    EXPECT_EQ(sequence.intensity.back(), 0.0f);
  }
}

TEST(SyntheticDataset, OptionsAreValidated) {
  EXPECT_THROW(generateSyntheticDataset(small().withSubjects(0)), std::invalid_argument);
  EXPECT_THROW(generateSyntheticDataset(small().withFrames(5)), std::invalid_argument);
  EXPECT_THROW(generateSyntheticDataset(small().withHeldOut("grin")), std::invalid_argument);
  EXPECT_THROW(generateSyntheticDataset(small().withExpressions({"eyebrow", "eyebrow"})),
               std::invalid_argument);
  EXPECT_THROW(small()
                   .withProtocol(SyntheticProtocol::Extrapolation)
                   .withExpressions({"eyebrow", "mouth_up"})
                   .validate(),
               std::invalid_argument);  // high_smile is not among them
  EXPECT_THROW(small().withSubjects(100000).validate(), std::invalid_argument);
  try {
    small().withHeldOut("grin").validate();
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("held-out expression"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("mouth_extreme"), std::string::npos) << error.what();
  }
  EXPECT_EQ(protocolFromName("extrapolation"), SyntheticProtocol::Extrapolation);
  EXPECT_THROW(protocolFromName("random"), std::invalid_argument);
}

// Like a real 3DMM's, the spectrum has a long tail: PCA with 32 components leaves a residual well above
// zero on held-out frames.
TEST(SyntheticDataset, PcaLeavesRealResidualAtThirtyTwoComponents) {
  const Dataset dataset = generateSyntheticDataset(SyntheticDatasetOptions().withSubjects(8).withFrames(20));
  const auto dimension = static_cast<int64_t>(dataset.vertexCount() * 3);
  const torch::Tensor train = torch::from_blob(const_cast<float*>(dataset.train.positions.data()),
                                               {static_cast<int64_t>(dataset.train.count), dimension});
  const torch::Tensor test = torch::from_blob(const_cast<float*>(dataset.test.positions.data()),
                                              {static_cast<int64_t>(dataset.test.count), dimension});
  const PcaModel pca = PcaModel::fit(train, 32);
  double errors[3] = {};
  const int sizes[3] = {8, 16, 32};
  for (int k = 0; k < 3; ++k) {
    const torch::Tensor codes = pca.encode(test).narrow(1, 0, sizes[k]);
    const torch::Tensor back = pca.decode(codes);
    errors[k] = (back - test).view({test.size(0), -1, 3}).norm(2, 2).mean().item<double>();
  }
  std::printf(
      "[ dataset ] PCA mean per-vertex error on interpolation test frames: 8: %.3f mm, 16: %.3f mm, 32: %.3f "
      "mm\n",
      errors[0], errors[1], errors[2]);
  EXPECT_GT(errors[0], errors[1]);
  EXPECT_GT(errors[1], errors[2]);
  EXPECT_GT(errors[2], 0.12);
}

}  // namespace
}  // namespace n3dmm
