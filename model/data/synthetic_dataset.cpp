#include "model/data/synthetic_dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "model/core/random.h"
#include "model/data/expression_sequences.h"
#include "model/data/synthetic_heads.h"

namespace n3dmm {
namespace {

constexpr double kMaxPositionBytes = 8.0 * (1ull << 30);
// Soft-tissue jitter: like the frame-to-frame noise of registered scans, every frame but the neutral ends
// adds a random mix of a few smooth fields of the mobile face, drawn per sequence.
constexpr int kJitterFields = 3;
constexpr double kJitterScale = 0.16;  // sigma of the first style coefficient, mm

// kJitterFields displacement fields for one sequence.
std::vector<std::vector<float>> jitterFields(const SyntheticHeadModel& model, Random& random) {
  std::vector<std::vector<float>> fields;
  for (int m = 0; m < kJitterFields; ++m) {
    std::vector<float> coefficients(model.styleFieldCount());
    for (size_t k = 0; k < coefficients.size(); ++k) {
      coefficients[k] =
          static_cast<float>(kJitterScale * random.normal() * std::pow(static_cast<double>(k + 1), -0.35));
    }
    fields.push_back(model.expressionStyle(coefficients));
  }
  return fields;
}
constexpr size_t kMaxFrames = 1000;

// Independent streams per subject and per sequence, so that subject k does not depend on how many others
// there are or on the frame count.
uint64_t streamSeed(uint64_t seed, uint64_t subject, uint64_t kind) {
  Random mix(seed ^ (0x9E3779B97F4A7C15ull * (subject + 1)) ^ (0xC2B2AE3D27D4EB4Full * (kind + 1)));
  return mix.nextU64();
}

}  // namespace

std::string protocolName(SyntheticProtocol protocol) {
  return protocol == SyntheticProtocol::Interpolation ? "interpolation" : "extrapolation";
}

SyntheticProtocol protocolFromName(const std::string& name) {
  if (name == "interpolation") return SyntheticProtocol::Interpolation;
  if (name == "extrapolation") return SyntheticProtocol::Extrapolation;
  throw std::invalid_argument("unknown protocol '" + name + "' (expected interpolation or extrapolation)");
}

std::vector<size_t> SyntheticDatasetOptions::kinds() const {
  std::vector<size_t> indices;
  if (expressions.empty()) {
    for (size_t k = 0; k < kExpressionKindCount; ++k) indices.push_back(k);
    return indices;
  }
  for (const std::string& name : expressions) indices.push_back(expressionKindIndex(name));
  std::sort(indices.begin(), indices.end());
  return indices;
}

size_t SyntheticDatasetOptions::meshCount() const {
  return subjects * (expressions.empty() ? kExpressionKindCount : expressions.size()) * framesPerSequence;
}

void SyntheticDatasetOptions::validate() const {
  auto fail = [](const std::string& field, const std::string& problem) {
    throw std::invalid_argument("synthetic dataset: " + field + ": " + problem);
  };
  if (subjects < 1) fail("subjects", "expected at least 1, got 0");
  if (framesPerSequence < kInterpolationTestEvery || framesPerSequence > kMaxFrames) {
    fail("frames", "expected " + std::to_string(kInterpolationTestEvery) + " .. " +
                       std::to_string(kMaxFrames) + " per sequence, got " +
                       std::to_string(framesPerSequence));
  }
  std::vector<size_t> performed;
  try {
    performed = kinds();
  } catch (const std::invalid_argument& error) {
    fail("expressions", error.what());
  }
  if (std::adjacent_find(performed.begin(), performed.end()) != performed.end()) {
    fail("expressions", "an expression is listed twice");
  }
  size_t heldOut = 0;
  try {
    heldOut = expressionKindIndex(heldOutExpression);
  } catch (const std::invalid_argument& error) {
    fail("held-out expression", error.what());
  }
  if (protocol == SyntheticProtocol::Extrapolation) {
    if (std::find(performed.begin(), performed.end(), heldOut) == performed.end()) {
      fail("held-out expression", "'" + heldOutExpression + "' is not among the expressions performed");
    }
    if (performed.size() < 2)
      fail("expressions", "the extrapolation protocol needs a second expression to train on");
  }
  // About 6,000 vertices of 12 bytes each per mesh; refuse sizes that cannot fit before allocating.
  const double requested = static_cast<double>(meshCount()) * 6500.0 * 12.0;
  if (requested > kMaxPositionBytes) {
    fail("subjects x frames",
         std::to_string(meshCount()) + " meshes need about " +
             std::to_string(static_cast<long long>(requested / (1 << 20))) + " MiB, more than the " +
             std::to_string(static_cast<long long>(kMaxPositionBytes / (1 << 20))) + " MiB allowed");
  }
}

std::string syntheticMeshLabel(size_t subject, size_t kind, size_t frame) {
  char text[96];
  std::snprintf(text, sizeof text, "subject%02zu/%s/frame%03zu", subject + 1,
                expressionKindNames().at(kind).c_str(), frame);
  return text;
}

Dataset generateSyntheticDataset(const SyntheticDatasetOptions& options) {
  options.validate();
  return generateSyntheticDataset(SyntheticHeadModel(), options);
}

Dataset generateSyntheticDataset(const SyntheticHeadModel& model, const SyntheticDatasetOptions& options) {
  options.validate();
  const size_t heldOut = expressionKindIndex(options.heldOutExpression);
  const size_t frames = options.framesPerSequence, identityCount = model.identityCount();
  const size_t named = model.namedIdentityCount(), expressionCount = model.parameterCount() - identityCount;
  Dataset dataset;
  dataset.templateMesh = model.templateMesh();
  for (size_t i = 0; i < named; ++i) dataset.attributeNames.push_back(model.parameterNames()[i]);
  for (size_t i = identityCount; i < model.parameterCount(); ++i)
    dataset.attributeNames.push_back(model.parameterNames()[i]);
  dataset.attributeNames.push_back("expression_intensity");
  const size_t vertexCount = dataset.vertexCount(), attributeCount = dataset.attributeNames.size();
  auto isTest = [&](size_t kind, size_t frame) {
    return options.protocol == SyntheticProtocol::Interpolation
               ? frame % kInterpolationTestEvery == kInterpolationTestEvery - 1
               : kind == heldOut;
  };
  const std::vector<size_t> kinds = options.kinds();
  size_t testCount = 0;
  for (size_t kind : kinds) {
    for (size_t f = 0; f < frames; ++f) testCount += isTest(kind, f) ? options.subjects : 0;
  }
  const size_t trainCount = options.meshCount() - testCount;
  for (auto [set, count] :
       {std::pair<MeshSet*, size_t>{&dataset.train, trainCount}, {&dataset.test, testCount}}) {
    set->positions.reserve(count * vertexCount * 3);
    set->attributes.reserve(count * attributeCount);
    set->labels.reserve(count);
  }

  std::vector<float> parameters(model.parameterCount(), 0.0f), identity(vertexCount * 3),
      mesh(vertexCount * 3);
  for (size_t subject = 0; subject < options.subjects; ++subject) {
    Random subjectRandom(streamSeed(options.seed, subject, kExpressionKindCount));
    std::fill(parameters.begin(), parameters.end(), 0.0f);
    model.sampleIdentity(subjectRandom, parameters.data());
    const SubjectStyle style = sampleSubjectStyle(subjectRandom, model.styleFieldCount());
    model.generateIdentity(parameters.data(), identity.data());
    for (size_t kind : kinds) {
      Random sequenceRandom(streamSeed(options.seed, subject, kind));
      const ExpressionSequence sequence = expressionSequence(model, kind, style, frames, sequenceRandom);
      const std::vector<float> shape = model.expressionStyle(style.shape[kind]);
      const std::vector<std::vector<float>> jitter = jitterFields(model, sequenceRandom);
      for (size_t f = 0; f < frames; ++f) {
        std::copy(sequence.actions[f].begin(), sequence.actions[f].end(),
                  parameters.begin() + static_cast<long>(identityCount));
        mesh = identity;
        model.applyExpression(parameters.data(), mesh.data());
        const float amount = sequence.intensity[f];
        if (amount != 0) {
          for (size_t i = 0; i < mesh.size(); ++i) mesh[i] += amount * shape[i];
        }
        for (const std::vector<float>& field : jitter) {
          const auto weight = static_cast<float>(sequenceRandom.normal());
          if (f == 0 || f + 1 == frames) continue;  // the sequence's ends stay exactly neutral
          for (size_t i = 0; i < mesh.size(); ++i) mesh[i] += weight * field[i];
        }
        MeshSet& set = isTest(kind, f) ? dataset.test : dataset.train;
        set.positions.insert(set.positions.end(), mesh.begin(), mesh.end());
        set.attributes.insert(set.attributes.end(), parameters.begin(),
                              parameters.begin() + static_cast<long>(named));
        set.attributes.insert(set.attributes.end(), sequence.actions[f].begin(), sequence.actions[f].end());
        set.attributes.push_back(sequence.intensity[f]);
        set.labels.push_back(syntheticMeshLabel(subject, kind, f));
        ++set.count;
      }
    }
  }
  (void)expressionCount;
  dataset.description =
      "synthetic heads (" + protocolName(options.protocol) + " protocol" +
      (options.protocol == SyntheticProtocol::Extrapolation ? ", " + options.heldOutExpression + " held out"
                                                            : "") +
      ", seed " + std::to_string(options.seed) + ", " + std::to_string(options.subjects) + " subjects x " +
      std::to_string(kinds.size()) + " expressions x " + std::to_string(frames) +
      " frames: " + std::to_string(dataset.train.count) + " train, " + std::to_string(dataset.test.count) +
      " test, " + std::to_string(vertexCount) + " vertices: head with mouth cavity and two eyeballs)";
  return dataset;
}

}  // namespace n3dmm
