#include "model/format/checkpoint.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "model/core/atomic_file.h"
#include "model/core/random.h"
#include "model/geometry/hierarchy_spirals.h"
#include "tests/model/core/cpu_time.h"
#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

namespace fs = std::filesystem;
using testing::appendMesh;
using testing::gridMesh;
using testing::sphereMesh;

// -----------------------------------------------------------------------------------------------------------
// Building checkpoints from real geometry and made-up weights

struct Recipe {
  Mesh templateMesh;
  std::vector<int> factors;
  int latentSize = 8;
  int filters = 8;
  std::string preset;  // a paper preset instead of `filters` when set
  size_t sampleCount = 3;
  bool sampleAttributes = true;
  int pcaComponents = 2;
  bool autoencoder = true;
  bool generator = true;
  bool semanticDirections = true;
  size_t optimizerBytes = 300;
};

Architecture architectureFor(const Recipe& recipe, int latentSize) {
  if (!recipe.preset.empty()) return Architecture::fromPreset(recipe.preset, latentSize);
  Architecture architecture;
  architecture.preset = "custom";
  architecture.factors = recipe.factors;
  const size_t levels = recipe.factors.size();
  architecture.encoderFilters.assign(levels, recipe.filters);
  architecture.decoderFilters.assign(levels + 1, recipe.filters);
  architecture.hops.assign(levels + 1, 1);
  architecture.dilation.assign(levels + 1, 1);
  architecture.latentSize = latentSize;
  architecture.validate();
  return architecture;
}

torch::Tensor randomTensor(Random& random, const std::vector<int64_t>& sizes,
                           torch::ScalarType type = torch::kFloat) {
  torch::Tensor values = torch::empty(sizes, torch::kDouble);
  double* data = values.data_ptr<double>();
  for (int64_t i = 0; i < values.numel(); ++i) data[i] = random.normal();
  return values.to(type);
}

// Tensors shaped like a spiral autoencoder's parameters and buffers, named as named_parameters() would.
NamedTensors madeUpWeights(Random& random, const Architecture& architecture, const MeshHierarchy& hierarchy,
                           const std::vector<SpiralSet>& spirals, const std::string& prefix) {
  NamedTensors weights;
  const size_t levels = architecture.factors.size();
  int64_t channels = 3;
  for (size_t level = 0; level < levels; ++level) {
    const int64_t out = architecture.encoderFilters[level];
    const std::string name = prefix + "encoder.convs." + std::to_string(level);
    weights.emplace_back(name + ".weight", randomTensor(random, {out, channels * spirals[level].length}));
    weights.emplace_back(name + ".bias", randomTensor(random, {out}));
    channels = out;
  }
  const auto coarse = static_cast<int64_t>(hierarchy.levels.back().mesh.vertexCount());
  const int64_t latent = architecture.latentSize;
  weights.emplace_back(prefix + "encoder.fc.weight", randomTensor(random, {latent, coarse * channels}));
  weights.emplace_back(prefix + "encoder.fc.bias", randomTensor(random, {latent}));
  channels = architecture.decoderFilters[0];
  weights.emplace_back(prefix + "decoder.fc.weight", randomTensor(random, {coarse * channels, latent}));
  weights.emplace_back(prefix + "decoder.fc.bias", randomTensor(random, {coarse * channels}));
  for (size_t step = 0; step < levels; ++step) {
    const size_t level = levels - 1 - step;
    const int64_t out = architecture.decoderFilters[step + 1];
    const std::string name = prefix + "decoder.convs." + std::to_string(step);
    weights.emplace_back(name + ".weight", randomTensor(random, {out, channels * spirals[level].length}));
    weights.emplace_back(name + ".bias", randomTensor(random, {out}));
    channels = out;
  }
  weights.emplace_back(prefix + "decoder.final.weight",
                       randomTensor(random, {3, channels * spirals[0].length}));
  weights.emplace_back(prefix + "decoder.final.bias", randomTensor(random, {3}, torch::kDouble));
  // A buffer as the network registers it, and values whose bits a careless copy would change.
  const SpiralSet& first = spirals[0];
  weights.emplace_back(
      prefix + "encoder.spirals.0",
      torch::tensor(std::vector<int64_t>(first.indices.begin(), first.indices.end()), torch::kLong));
  weights.emplace_back(prefix + "special", torch::tensor({-0.0f, std::numeric_limits<float>::quiet_NaN(),
                                                          std::numeric_limits<float>::infinity(),
                                                          std::numeric_limits<float>::denorm_min()}));
  return weights;
}

TrainingState madeUpTraining(Random& random, size_t optimizerBytes, int64_t epoch) {
  TrainingState training;
  for (size_t i = 0; i < optimizerBytes; ++i) training.optimizerState += static_cast<char>(random.below(256));
  training.epoch = epoch;
  training.stepInEpoch = 3;
  training.globalStep = epoch * 40 + 3;
  training.learningRate = 1e-3 * std::pow(0.99, static_cast<double>(epoch));
  training.bestValidationError = 0.123456789;
  training.bestEpoch = epoch - 1;
  training.seed = 0xfedcba9876543210ull;  // above INT64_MAX: stored as the same 64 bits
  training.secondsTrained = 12.5;
  for (int64_t e = 0; e < epoch; ++e) {
    training.trainLossPerEpoch.push_back(1.0 / static_cast<double>(e + 1));
    training.validationErrorPerEpoch.push_back(2.0 / static_cast<double>(e + 2));
  }
  return training;
}

Checkpoint makeCheckpoint(const Recipe& recipe, uint64_t seed = 5) {
  Random random(seed);
  Checkpoint checkpoint;
  checkpoint.templateMesh = recipe.templateMesh;
  checkpoint.hierarchy = buildMeshHierarchy(recipe.templateMesh, recipe.factors);
  const Architecture autoencoderArchitecture = architectureFor(recipe, recipe.latentSize);
  HierarchySpiralOptions spiralOptions;
  spiralOptions.hops = autoencoderArchitecture.hops;
  spiralOptions.dilation = autoencoderArchitecture.dilation;
  checkpoint.spirals = buildHierarchySpirals(checkpoint.hierarchy, spiralOptions);
  const size_t vertexCount = recipe.templateMesh.vertexCount();

  MeshSet& samples = checkpoint.sampleMeshes;
  samples.count = recipe.sampleCount;
  for (size_t s = 0; s < recipe.sampleCount; ++s) {
    for (float coordinate : recipe.templateMesh.positions) {
      samples.positions.push_back(coordinate + 0.05f * static_cast<float>(random.normal()));
    }
    samples.labels.push_back(s == 1 ? "" : "subject " + std::to_string(s) + "/expression/frame");
    if (recipe.sampleAttributes) {
      samples.attributes.push_back(static_cast<float>(random.uniform()));
      samples.attributes.push_back(static_cast<float>(s));
    }
  }
  if (recipe.sampleAttributes && recipe.sampleCount > 0)
    checkpoint.sampleAttributeNames = {"jaw open", "smile"};
  MeshSet fitSet = samples;
  if (fitSet.count == 0) {
    fitSet.positions = recipe.templateMesh.positions;
    fitSet.count = 1;
  }
  checkpoint.normalisation = Normalisation::fit(fitSet, vertexCount);

  if (recipe.autoencoder) {
    AutoencoderPart part;
    part.architecture = autoencoderArchitecture;
    part.weights = madeUpWeights(random, part.architecture, checkpoint.hierarchy, checkpoint.spirals, "");
    part.training = madeUpTraining(random, recipe.optimizerBytes, 7);
    const int64_t d = recipe.latentSize;
    part.latentStatistics.mean = randomTensor(random, {d});
    part.latentStatistics.covariance = randomTensor(random, {d, d}, torch::kDouble);
    if (recipe.semanticDirections) {
      for (const char* name : {"jaw_open_deg",
                               "nose length (mm) \xe2\x80\x94 Gr"
                               "\xc3\xb6\xc3\x9f"
                               "e"}) {
        SemanticDirection direction;
        direction.name = name;
        for (int64_t i = 0; i < d; ++i) direction.direction.push_back(static_cast<float>(random.normal()));
        for (int64_t i = 0; i < d; ++i) direction.readout.push_back(static_cast<float>(random.normal()));
        direction.readoutIntercept = static_cast<float>(random.normal());
        direction.low = -static_cast<float>(random.uniform());
        direction.high = static_cast<float>(random.uniform(1, 25));
        direction.mean = static_cast<float>(random.uniform(direction.low, direction.high));
        direction.r2 = static_cast<float>(random.uniform());
        part.semanticDirections.push_back(std::move(direction));
      }
    }
    checkpoint.autoencoder = std::move(part);
  }
  if (recipe.generator) {
    GeneratorPart part;
    part.architecture = architectureFor(recipe, recipe.latentSize + 2);
    part.weights =
        madeUpWeights(random, part.architecture, checkpoint.hierarchy, checkpoint.spirals, "generator.");
    part.training = madeUpTraining(random, recipe.optimizerBytes / 2, 3);
    const int64_t d = part.architecture.latentSize;
    part.prior.kind = "normal";
    part.prior.mean = torch::zeros({d});
    part.prior.scale = torch::rand({d}) + 0.5;
    checkpoint.generator = std::move(part);
  }
  if (recipe.pcaComponents > 0) {
    const auto dimension = static_cast<int64_t>(vertexCount * 3);
    PcaModel pca;
    pca.mean = torch::tensor(checkpoint.normalisation.mean, torch::kFloat);
    pca.components = randomTensor(random, {recipe.pcaComponents, dimension});
    pca.variances = randomTensor(random, {recipe.pcaComponents}, torch::kDouble).abs();
    checkpoint.pca = std::move(pca);
  }
  checkpoint.metadata = {{"dataset", "synthetic faces (seed 1), 3 splits"},
                         {"epochs", "7"},
                         {"test_error_network", "0.51234"},
                         {"test_error_pca", "0.9"},
                         {"training_seconds", "12.5"},
                         {"command_line", "n3dmm train --data 'a b' --epochs=7\n--note \"x = y\""},
                         {"n3dmm_version", "0.1.0"},
                         {"created",
                          "2026-12-12T22:00:00Z \xe2\x80\x94 Gr\xc3\xbc\xc3\x9f"
                          "e"}};
  return checkpoint;
}

Mesh twoComponentTemplate() {
  Mesh mesh = gridMesh(8, 7);
  appendMesh(mesh, sphereMesh(6, 8, 1.5f, 3, 3, 4));
  return mesh;
}

Recipe smallRecipe() {
  Recipe recipe;
  recipe.templateMesh = twoComponentTemplate();
  recipe.factors = {2, 2};
  return recipe;
}

// The smallest useful file, for the exhaustive corruption loops.
Recipe tinyRecipe() {
  Recipe recipe;
  recipe.templateMesh = gridMesh(4, 4);
  recipe.factors = {2};
  recipe.latentSize = 2;
  recipe.filters = 2;
  recipe.sampleCount = 1;
  recipe.pcaComponents = 1;
  recipe.generator = false;
  recipe.optimizerBytes = 16;
  return recipe;
}

// -----------------------------------------------------------------------------------------------------------
// Comparing

template <typename T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expectSameTensor(const torch::Tensor& a, const torch::Tensor& b, const std::string& what) {
  ASSERT_TRUE(a.defined()) << what;
  ASSERT_TRUE(b.defined()) << what;
  EXPECT_EQ(a.scalar_type(), b.scalar_type()) << what;
  ASSERT_EQ(a.sizes().vec(), b.sizes().vec()) << what;
  const torch::Tensor ca = a.contiguous(), cb = b.contiguous();
  EXPECT_EQ(std::memcmp(ca.data_ptr(), cb.data_ptr(), static_cast<size_t>(ca.numel() * ca.element_size())), 0)
      << what << " differs in its bits";
}

void expectSameWeights(const NamedTensors& a, const NamedTensors& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].first, b[i].first);
    expectSameTensor(a[i].second, b[i].second, a[i].first);
  }
}

void expectSameTraining(const TrainingState& a, const TrainingState& b) {
  EXPECT_EQ(a.optimizerState, b.optimizerState);
  EXPECT_EQ(a.epoch, b.epoch);
  EXPECT_EQ(a.stepInEpoch, b.stepInEpoch);
  EXPECT_EQ(a.globalStep, b.globalStep);
  EXPECT_EQ(a.learningRate, b.learningRate);
  EXPECT_EQ(a.bestValidationError, b.bestValidationError);
  EXPECT_EQ(a.bestEpoch, b.bestEpoch);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.secondsTrained, b.secondsTrained);
  EXPECT_TRUE(sameBits(a.trainLossPerEpoch, b.trainLossPerEpoch));
  EXPECT_TRUE(sameBits(a.validationErrorPerEpoch, b.validationErrorPerEpoch));
}

void expectSameMesh(const Mesh& a, const Mesh& b) {
  EXPECT_TRUE(sameBits(a.positions, b.positions));
  EXPECT_EQ(a.triangles, b.triangles);
}

void expectSameMatrix(const SparseMatrix& a, const SparseMatrix& b) {
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.cols, b.cols);
  EXPECT_EQ(a.rowStart, b.rowStart);
  EXPECT_EQ(a.columns, b.columns);
  EXPECT_TRUE(sameBits(a.values, b.values));
}

void expectSameCheckpoint(const Checkpoint& a, const Checkpoint& b) {
  expectSameMesh(a.templateMesh, b.templateMesh);
  ASSERT_EQ(a.hierarchy.levels.size(), b.hierarchy.levels.size());
  EXPECT_EQ(a.hierarchy.componentCount, b.hierarchy.componentCount);
  for (size_t level = 0; level < a.hierarchy.levels.size(); ++level) {
    SCOPED_TRACE("level " + std::to_string(level));
    expectSameMesh(a.hierarchy.levels[level].mesh, b.hierarchy.levels[level].mesh);
    EXPECT_EQ(a.hierarchy.levels[level].componentOfVertex, b.hierarchy.levels[level].componentOfVertex);
  }
  EXPECT_EQ(a.hierarchy.keptVertices, b.hierarchy.keptVertices);
  ASSERT_EQ(a.hierarchy.down.size(), b.hierarchy.down.size());
  ASSERT_EQ(a.hierarchy.up.size(), b.hierarchy.up.size());
  for (size_t i = 0; i < a.hierarchy.down.size(); ++i) {
    expectSameMatrix(a.hierarchy.down[i], b.hierarchy.down[i]);
    expectSameMatrix(a.hierarchy.up[i], b.hierarchy.up[i]);
  }
  ASSERT_EQ(a.spirals.size(), b.spirals.size());
  for (size_t level = 0; level < a.spirals.size(); ++level) {
    const SpiralSet& x = a.spirals[level];
    const SpiralSet& y = b.spirals[level];
    EXPECT_EQ(x.vertexCount, y.vertexCount);
    EXPECT_EQ(x.length, y.length);
    EXPECT_EQ(x.indices, y.indices);
    EXPECT_EQ(x.references, y.references);
    EXPECT_EQ(x.meanNaturalLength, y.meanNaturalLength);
    EXPECT_EQ(x.stdNaturalLength, y.stdNaturalLength);
    EXPECT_EQ(x.paddedCount, y.paddedCount);
    EXPECT_EQ(x.truncatedCount, y.truncatedCount);
  }
  EXPECT_TRUE(sameBits(a.normalisation.mean, b.normalisation.mean));
  EXPECT_TRUE(sameBits(a.normalisation.std, b.normalisation.std));
  ASSERT_EQ(a.autoencoder.has_value(), b.autoencoder.has_value());
  if (a.autoencoder) {
    EXPECT_EQ(a.autoencoder->architecture.toText(), b.autoencoder->architecture.toText());
    expectSameWeights(a.autoencoder->weights, b.autoencoder->weights);
    expectSameTraining(a.autoencoder->training, b.autoencoder->training);
    expectSameTensor(a.autoencoder->latentStatistics.mean, b.autoencoder->latentStatistics.mean,
                     "latent mean");
    expectSameTensor(a.autoencoder->latentStatistics.covariance, b.autoencoder->latentStatistics.covariance,
                     "latent covariance");
    const auto& x = a.autoencoder->semanticDirections;
    const auto& y = b.autoencoder->semanticDirections;
    ASSERT_EQ(x.size(), y.size());
    for (size_t k = 0; k < x.size(); ++k) {
      EXPECT_EQ(x[k].name, y[k].name);
      EXPECT_TRUE(sameBits(x[k].direction, y[k].direction)) << x[k].name;
      EXPECT_TRUE(sameBits(x[k].readout, y[k].readout)) << x[k].name;
      EXPECT_TRUE(
          sameBits(std::vector<float>{x[k].readoutIntercept}, std::vector<float>{y[k].readoutIntercept}))
          << x[k].name;
      EXPECT_TRUE(sameBits(std::vector<float>{x[k].mean, x[k].low, x[k].high, x[k].r2},
                           std::vector<float>{y[k].mean, y[k].low, y[k].high, y[k].r2}))
          << x[k].name;
    }
  }
  ASSERT_EQ(a.generator.has_value(), b.generator.has_value());
  if (a.generator) {
    EXPECT_EQ(a.generator->architecture.toText(), b.generator->architecture.toText());
    expectSameWeights(a.generator->weights, b.generator->weights);
    expectSameTraining(a.generator->training, b.generator->training);
    EXPECT_EQ(a.generator->prior.kind, b.generator->prior.kind);
    expectSameTensor(a.generator->prior.mean, b.generator->prior.mean, "prior mean");
    expectSameTensor(a.generator->prior.scale, b.generator->prior.scale, "prior scale");
  }
  ASSERT_EQ(a.pca.has_value(), b.pca.has_value());
  if (a.pca) {
    expectSameTensor(a.pca->mean, b.pca->mean, "pca mean");
    expectSameTensor(a.pca->components, b.pca->components, "pca components");
    expectSameTensor(a.pca->variances, b.pca->variances, "pca variances");
  }
  EXPECT_EQ(a.metadata, b.metadata);
  EXPECT_EQ(a.sampleMeshes.count, b.sampleMeshes.count);
  EXPECT_TRUE(sameBits(a.sampleMeshes.positions, b.sampleMeshes.positions));
  EXPECT_EQ(a.sampleMeshes.labels, b.sampleMeshes.labels);
  EXPECT_TRUE(sameBits(a.sampleMeshes.attributes, b.sampleMeshes.attributes));
  EXPECT_EQ(a.sampleAttributeNames, b.sampleAttributeNames);
}

// -----------------------------------------------------------------------------------------------------------
// Helpers for files

fs::path scratchDirectory(const std::string& name) {
  const fs::path directory = fs::temp_directory_path() / ("n3dmm_checkpoint_test_" + name);
  fs::remove_all(directory);
  fs::create_directories(directory);
  return directory;
}

std::set<std::string> filesIn(const fs::path& directory) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(directory)) names.insert(entry.path().filename().string());
  return names;
}

std::string loadError(const std::string& bytes, const std::string& source = "edited.n3dmm") {
  try {
    decodeCheckpoint(ArchiveReader::fromBytes(bytes, source));
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

void copySection(const ArchiveReader& in, const std::string& name, ArchiveWriter& out) {
  switch (in.kind(name)) {
    case SectionKind::Text:
      out.addText(name, in.text(name));
      break;
    case SectionKind::Bytes:
      out.addBytes(name, in.bytes(name));
      break;
    default:
      out.addTensor(name, in.tensor(name));
      break;
  }
}

// A valid archive with one section replaced (or dropped), bypassing saveCheckpoint's validation, as a
// damaged or hand-made file would.
using Edit = std::function<void(const ArchiveReader& in, ArchiveWriter& out)>;
std::string edited(const std::string& file, const std::string& target, const Edit& edit) {
  const ArchiveReader in = ArchiveReader::fromBytes(file, "original");
  EXPECT_TRUE(in.has(target)) << target;
  ArchiveWriter out;
  for (const std::string& name : in.sectionNames()) {
    if (name == target) {
      edit(in, out);
    } else {
      copySection(in, name, out);
    }
  }
  return out.toBytes();
}

std::string withInt32(const std::string& file, const std::string& target, size_t index, int32_t value) {
  return edited(file, target, [&](const ArchiveReader& in, ArchiveWriter& out) {
    std::vector<int32_t> values = in.int32s(target);
    values.at(index) = value;
    out.addInt32s(target, in.shape(target), values);
  });
}

std::string withFloats(const std::string& file, const std::string& target, const Shape& shape, float value) {
  return edited(file, target, [&](const ArchiveReader&, ArchiveWriter& out) {
    size_t count = 1;
    for (uint64_t extent : shape) count *= extent;
    out.addFloats(target, shape, std::vector<float>(count, value));
  });
}

std::string withText(const std::string& file, const std::string& target, const std::string& text) {
  return edited(file, target, [&](const ArchiveReader&, ArchiveWriter& out) { out.addText(target, text); });
}

void expectRefused(const std::string& bytes, const std::string& section, const std::string& detail) {
  const std::string message = loadError(bytes);
  EXPECT_EQ(message.rfind("edited.n3dmm: section '" + section + "': ", 0), 0u) << message;
  EXPECT_NE(message.find(detail), std::string::npos) << message;
}

struct FileSizeLimit {
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved);
    previousHandler = std::signal(SIGXFSZ, SIG_IGN);  // else exceeding the limit kills the process
    rlimit limited = saved;
    limited.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limited);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved);
    std::signal(SIGXFSZ, previousHandler);
  }
  rlimit saved{};
  void (*previousHandler)(int) = nullptr;
};

// -----------------------------------------------------------------------------------------------------------
// Tests

TEST(Checkpoint, RoundTripsEveryFieldBitForBit) {
  const Checkpoint original = makeCheckpoint(smallRecipe());
  ASSERT_EQ(original.hierarchy.levels.size(), 3u);
  ASSERT_EQ(original.hierarchy.componentCount, 2);
  const fs::path directory = scratchDirectory("round_trip");
  const fs::path path = directory / "model.n3dmm";
  saveCheckpoint(path, original);
  const Checkpoint loaded = loadCheckpoint(path);
  expectSameCheckpoint(original, loaded);
  // Writing what was read gives the same bytes: the encoding is canonical.
  saveCheckpoint(directory / "again.n3dmm", loaded);
  EXPECT_EQ(readFileBytes(directory / "again.n3dmm"), readFileBytes(path));
  EXPECT_EQ(filesIn(directory), (std::set<std::string>{"model.n3dmm", "again.n3dmm"}));
  fs::remove_all(directory);
}

TEST(Checkpoint, AutoencoderOnlyGeneratorOnlyAndMinimalFilesRoundTrip) {
  Recipe autoencoderOnly = smallRecipe();
  autoencoderOnly.generator = false;
  Recipe generatorOnly = smallRecipe();
  generatorOnly.autoencoder = false;
  Recipe minimal = smallRecipe();
  minimal.generator = false;
  minimal.pcaComponents = 0;
  minimal.sampleCount = 0;
  Recipe noAttributes = smallRecipe();
  noAttributes.sampleAttributes = false;
  noAttributes.semanticDirections = false;
  for (const Recipe* recipe : {&autoencoderOnly, &generatorOnly, &minimal, &noAttributes}) {
    Checkpoint original = makeCheckpoint(*recipe);
    if (recipe == &minimal) original.metadata.clear();
    const Checkpoint loaded =
        decodeCheckpoint(ArchiveReader::fromBytes(encodeCheckpoint(original, "m").toBytes(), "m"));
    expectSameCheckpoint(original, loaded);
  }

  Checkpoint neither = makeCheckpoint(minimal);
  neither.autoencoder.reset();
  try {
    encodeCheckpoint(neither, "neither.n3dmm");
    ADD_FAILURE() << "a checkpoint without any network was accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(
        std::string(error.what()),
        "neither.n3dmm: holds neither an autoencoder (section 'autoencoder/architecture') nor a generator "
        "(section 'generator/architecture')");
  }
}

TEST(Checkpoint, EveryBitFlipOfASavedFileIsRefused) {
  const fs::path directory = scratchDirectory("flip");
  const fs::path path = directory / "tiny.n3dmm";
  saveCheckpoint(path, makeCheckpoint(tinyRecipe()));
  const std::string file = readFileBytes(path);
  fs::remove_all(directory);
  ASSERT_NO_THROW(decodeCheckpoint(ArchiveReader::fromBytes(file, "tiny")));
  RecordProperty("tiny_file_bytes", static_cast<int>(file.size()));
  for (size_t position = 0; position < file.size(); ++position) {
    std::string flipped = file;
    flipped[position] = static_cast<char>(flipped[position] ^ (1 << (position % 8)));
    EXPECT_FALSE(loadError(flipped, "flipped").empty()) << "flipping byte " << position << " was not noticed";
  }
}

TEST(Checkpoint, EveryTruncationIsRefused) {
  const std::string file = encodeCheckpoint(makeCheckpoint(tinyRecipe()), "tiny").toBytes();
  for (size_t length = 0; length < file.size(); ++length) {
    EXPECT_FALSE(loadError(file.substr(0, length), "cut").empty()) << "cut at " << length;
  }
}

TEST(Checkpoint, ForeignEmptyAndNonCheckpointFilesAreRefused) {
  const std::string png = std::string(N3DMM_ASSIMP_MODELS_DIR) + "/glTF/BoxTextured-glTF/CesiumLogoFlat.png";
  try {
    loadCheckpoint(png);
    ADD_FAILURE() << "a PNG was accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), png + ": not an n3dmm checkpoint (bad magic)");
  }
  EXPECT_EQ(loadError(""), "edited.n3dmm: empty file, not an n3dmm checkpoint");
  ArchiveWriter other;
  other.addText("something/else", "an archive, but not a model");
  EXPECT_EQ(loadError(other.toBytes()), "edited.n3dmm: missing section 'template/positions'");
}

TEST(Checkpoint, CrossReferenceErrorsAreCaughtOnLoad) {
  const Checkpoint checkpoint = makeCheckpoint(smallRecipe());
  const std::string file = encodeCheckpoint(checkpoint, "good").toBytes();
  ASSERT_TRUE(loadError(file).empty()) << loadError(file);
  const auto v0 = static_cast<int32_t>(checkpoint.hierarchy.levels[0].mesh.vertexCount());
  const auto v1 = static_cast<int32_t>(checkpoint.hierarchy.levels[1].mesh.vertexCount());
  const std::string s0 = std::to_string(v0), s1 = std::to_string(v1);

  expectRefused(withInt32(file, "spirals/1/indices", 0, v1 + 1), "spirals/1/indices",
                "index 0 is " + std::to_string(v1 + 1) + ", expected 0 to " + s1);
  expectRefused(withInt32(file, "spirals/0/indices", 7, -1), "spirals/0/indices", "index 7 is -1");
  expectRefused(withInt32(file, "spirals/0/references", 0, v0), "spirals/0/references",
                "reference 0 is " + s0);
  expectRefused(withInt32(file, "hierarchy/kept_vertices/0", 2, v0), "hierarchy/kept_vertices/0",
                "entry 2 is " + s0 + ", expected 0 to " + std::to_string(v0 - 1));
  expectRefused(withInt32(file, "hierarchy/up/0/columns", 1, v1), "hierarchy/up/0/columns",
                "entry 1 is " + s1);
  expectRefused(withInt32(file, "hierarchy/up/1/row_start", 3, 0), "hierarchy/up/1/row_start",
                "offsets decrease");
  expectRefused(withInt32(file, "template/triangles", 5, v0), "template/triangles", "corner 5 is " + s0);
  expectRefused(withInt32(file, "hierarchy/level/2/triangles", 0, 1000), "hierarchy/level/2/triangles",
                "corner 0 is 1000");
  expectRefused(withInt32(file, "hierarchy/level/1/component_of_vertex", 0, 2),
                "hierarchy/level/1/component_of_vertex", "label 0 is 2, expected 0 to 1");
  expectRefused(withInt32(file, "hierarchy/component_count", 0, 0), "hierarchy/component_count",
                "0 components");
  const uint64_t v = static_cast<uint64_t>(v0);
  expectRefused(withFloats(file, "normalisation/std", {v, 3}, 0.0f), "normalisation/std",
                "value 0 is 0.000000, expected a finite value > 0");
  expectRefused(withFloats(file, "normalisation/mean", {v - 1, 3}, 0.0f), "normalisation/mean",
                "expected shape (" + s0 + ", 3), found (" + std::to_string(v0 - 1) + ", 3)");
  expectRefused(withFloats(file, "template/positions", {v, 3}, std::numeric_limits<float>::quiet_NaN()),
                "template/positions", "coordinate 0 of vertex 0 is not finite");
  expectRefused(withFloats(file, "autoencoder/latent/mean", {9}, 0.0f), "autoencoder/latent/mean",
                "expected shape (8), found (9)");
  expectRefused(
      withFloats(file, "pca/components", {2, 3 * v - 3}, 0.0f), "pca/components",
      "expected shape (2, " + std::to_string(3 * v) + "), found (2, " + std::to_string(3 * v - 3) + ")");
  expectRefused(withFloats(file, "generator/prior/scale", {10}, 0.0f), "generator/prior/scale",
                "every scale must be finite and > 0");

  Architecture deeper = checkpoint.autoencoder->architecture;
  deeper.factors.push_back(2);
  deeper.encoderFilters.push_back(8);
  deeper.decoderFilters.push_back(8);
  deeper.hops.push_back(1);
  deeper.dilation.push_back(1);
  expectRefused(withText(file, "autoencoder/architecture", deeper.toText()), "autoencoder/architecture",
                "4 levels, the hierarchy has 3");
  expectRefused(withText(file, "generator/architecture", "preset = custom\n"), "generator/architecture",
                "architecture: missing key 'factors'");
  expectRefused(withText(file, "samples/labels", std::string("one\0two\0", 8)), "samples/labels",
                "2 labels for 3 meshes");
  expectRefused(withText(file, "samples/labels", "no terminator"), "samples/labels", "not NUL-terminated");

  expectRefused(edited(file, "hierarchy/level_count",
                       [](const ArchiveReader&, ArchiveWriter& out) {
                         out.addInt64s("hierarchy/level_count", {}, {1000000000});
                       }),
                "hierarchy/level_count", "1000000000 levels, expected 1 to");
  EXPECT_EQ(loadError(edited(file, "normalisation/std", [](const ArchiveReader&, ArchiveWriter&) {})),
            "edited.n3dmm: missing section 'normalisation/std'");
  EXPECT_EQ(loadError(edited(file, "autoencoder/training/epoch",
                             [](const ArchiveReader&, ArchiveWriter& out) {
                               out.addDoubles("autoencoder/training/epoch", {}, {7.0});
                             })),
            "edited.n3dmm: section 'autoencoder/training/epoch': expected int64 array, found float64 array");
}

TEST(Checkpoint, SemanticDirectionsAreOptionalAndCheckedOnLoad) {
  // Files from before semantic directions have none and load as they are.
  Recipe without = smallRecipe();
  without.semanticDirections = false;
  const std::string plain = encodeCheckpoint(makeCheckpoint(without), "plain").toBytes();
  EXPECT_FALSE(ArchiveReader::fromBytes(plain, "plain").has("autoencoder/semantic/names"));
  EXPECT_TRUE(
      decodeCheckpoint(ArchiveReader::fromBytes(plain, "plain")).autoencoder->semanticDirections.empty());
  const Checkpoint bundled =
      loadCheckpoint(std::string(N3DMM_SOURCE_DIR) + "/resources/default-face-model.n3dmm");
  // The bundled model carries one direction per generating parameter of the default faces; its codes
  // determine the jaw opening, a large and non-linear deformation, almost completely.
  ASSERT_TRUE(bundled.autoencoder.has_value());
  const std::vector<SemanticDirection>& fitted = bundled.autoencoder->semanticDirections;
  EXPECT_EQ(fitted.size(), 35u);
  const auto jaw = std::find_if(fitted.begin(), fitted.end(), [](const SemanticDirection& direction) {
    return direction.name == "jaw_open_deg";
  });
  ASSERT_NE(jaw, fitted.end());
  EXPECT_GT(jaw->r2, 0.9f);

  const std::string file = encodeCheckpoint(makeCheckpoint(smallRecipe()), "good").toBytes();
  ASSERT_TRUE(loadError(file).empty()) << loadError(file);
  const std::string names = "autoencoder/semantic/names", directions = "autoencoder/semantic/directions",
                    statistics = "autoencoder/semantic/statistics";
  const auto withStatistics = [&](size_t index, float value) {
    return edited(file, statistics, [&](const ArchiveReader& in, ArchiveWriter& out) {
      std::vector<float> values = in.floats(statistics);
      values.at(index) = value;
      out.addFloats(statistics, in.shape(statistics), values);
    });
  };
  expectRefused(withFloats(file, directions, {2, 9}, 0.0f), directions,
                "direction 0 has 9 values, expected 8");
  expectRefused(withFloats(file, directions, {2, 8}, std::numeric_limits<float>::infinity()), directions,
                "direction 0, value 0 is not finite");
  expectRefused(withFloats(file, directions, {3, 8}, 0.0f), directions,
                "expected shape (2, *), found (3, 8)");
  expectRefused(withStatistics(4, 1000.0f), statistics,
                "direction 1: mean 1000.000000, low -0.");  // the mean above the high end
  expectRefused(withStatistics(1, std::numeric_limits<float>::quiet_NaN()), statistics,
                "expected finite with low <= mean <= high");
  expectRefused(withStatistics(3, 1.5f), statistics, "direction 0: r2 1.500000, expected 0 to 1");
  expectRefused(withStatistics(7, -0.25f), statistics, "direction 1: r2 -0.250000, expected 0 to 1");
  expectRefused(withText(file, names, std::string("jaw\0jaw\0", 8)), names, "duplicate name 'jaw'");
  expectRefused(withText(file, names, std::string("\0jaw\0", 5)), names, "direction 0 has an empty name");
  expectRefused(withText(file, names, ""), names, "no names");
  expectRefused(withText(file, names, std::string("one\0two\0three\0", 14)), directions,
                "expected shape (3, *), found (2, 8)");
  EXPECT_EQ(loadError(edited(file, statistics, [](const ArchiveReader&, ArchiveWriter&) {})),
            "edited.n3dmm: missing section 'autoencoder/semantic/statistics'");

  const std::string readout = "autoencoder/semantic/readout";
  expectRefused(withFloats(file, readout, {2, 8}, 0.0f), readout, "expected shape (2, 9), found (2, 8)");
  expectRefused(withFloats(file, readout, {2, 9}, std::numeric_limits<float>::quiet_NaN()), readout,
                "direction 0, value 0 is not finite");
  expectRefused(edited(file, readout,
                       [&](const ArchiveReader& in, ArchiveWriter& out) {
                         std::vector<float> values = in.floats(readout);
                         values.at(8) = std::numeric_limits<float>::infinity();
                         out.addFloats(readout, in.shape(readout), values);
                       }),
                readout, "direction 0: the intercept is not finite");
  // Files from before readouts were stored read each attribute one unit per step along its direction, its
  // mean at the mean code.
  const Checkpoint older = decodeCheckpoint(
      ArchiveReader::fromBytes(edited(file, readout, [](const ArchiveReader&, ArchiveWriter&) {}), "older"));
  const torch::Tensor meanTensor = older.autoencoder->latentStatistics.mean.to(torch::kFloat32).contiguous();
  const std::vector<float> meanCode(meanTensor.data_ptr<float>(), meanTensor.data_ptr<float>() + 8);
  for (const SemanticDirection& direction : older.autoencoder->semanticDirections) {
    SCOPED_TRACE(direction.name);
    EXPECT_NEAR(readAttribute(meanCode, direction), direction.mean, 1e-4);
    std::vector<float> stepped = meanCode;
    for (size_t i = 0; i < stepped.size(); ++i) stepped[i] += 2.0f * direction.direction[i];
    EXPECT_NEAR(readAttribute(stepped, direction), direction.mean + 2.0f, 1e-4);
  }
}

TEST(Checkpoint, InconsistentCheckpointsAreNotSavedAndTheOldFileStays) {
  const fs::path directory = scratchDirectory("refuse");
  const fs::path path = directory / "model.n3dmm";
  const Checkpoint good = makeCheckpoint(smallRecipe());
  saveCheckpoint(path, good);
  const std::string before = readFileBytes(path);

  Checkpoint badSpiral = good;
  badSpiral.spirals[2].indices[4] = static_cast<int32_t>(badSpiral.spirals[2].vertexCount + 1);
  Checkpoint badDown = good;
  badDown.hierarchy.down[0].columns[0] += 1;
  Checkpoint badLevel = good;
  badLevel.hierarchy.levels[0].mesh.positions[0] += 1;
  Checkpoint badWeights = good;
  badWeights.autoencoder->weights.emplace_back("encoder.fc.bias", torch::zeros({1}));
  Checkpoint badMetadata = good;
  badMetadata.metadata.emplace_back("epochs", "8");
  Checkpoint badLabel = good;
  badLabel.sampleMeshes.labels[0] += '\0';
  Checkpoint badPca = good;
  badPca.pca->variances = torch::zeros({3});
  Checkpoint badDirection = good;
  badDirection.autoencoder->semanticDirections[1].name = std::string("jaw\0", 4);
  Checkpoint shortDirection = good;
  shortDirection.autoencoder->semanticDirections[0].direction.pop_back();
  const std::vector<std::pair<const Checkpoint*, std::string>> cases = {
      {&badSpiral, "section 'spirals/2/indices': index 4 is"},
      {&badDown, "section 'hierarchy/kept_vertices/0': the down-sampling matrix does not select"},
      {&badLevel, "section 'template/positions': hierarchy level 0 is not the template mesh"},
      {&badWeights, "section 'autoencoder/weights/encoder.fc.bias': duplicate weight name"},
      {&badMetadata, "section 'metadata/epochs': duplicate metadata key"},
      {&badLabel, "section 'samples/labels': item 0 contains a NUL character"},
      {&badPca, "section 'pca/variances': expected shape (2), found (3)"},
      {&badDirection, "section 'autoencoder/semantic/names': direction 1 contains a NUL character"},
      {&shortDirection, "section 'autoencoder/semantic/directions': direction 0 has 7 values, expected 8"}};
  for (const auto& [checkpoint, expected] : cases) {
    try {
      saveCheckpoint(path, *checkpoint);
      ADD_FAILURE() << "saved despite: " << expected;
    } catch (const std::runtime_error& error) {
      EXPECT_EQ(std::string(error.what()).rfind(path.string() + ": " + expected, 0), 0u) << error.what();
    }
  }
  EXPECT_EQ(readFileBytes(path), before);
  EXPECT_EQ(filesIn(directory), std::set<std::string>{"model.n3dmm"});
  fs::remove_all(directory);
}

TEST(Checkpoint, FailedWriteLeavesTheOldFileIntactAndNoTemporaryFiles) {
  const fs::path directory = scratchDirectory("atomic");
  const fs::path path = directory / "model.n3dmm";
  saveCheckpoint(path, makeCheckpoint(tinyRecipe()));
  const std::string before = readFileBytes(path);
  Recipe larger = smallRecipe();
  larger.sampleCount = 20;
  const Checkpoint replacement = makeCheckpoint(larger, 9);
  ASSERT_GT(encodeCheckpoint(replacement, "r").toBytes().size(), 4 * before.size());
  {
    // A per-process file size limit makes the write fail even for root, as a full disk would.
    FileSizeLimit limit(static_cast<rlim_t>(2 * before.size()));
    try {
      saveCheckpoint(path, replacement);
      ADD_FAILURE() << "the write beyond the file size limit succeeded";
    } catch (const std::runtime_error& error) {
      EXPECT_EQ(std::string(error.what()).rfind(path.string() + ": ", 0), 0u) << error.what();
    }
  }
  EXPECT_EQ(readFileBytes(path), before);
  EXPECT_EQ(filesIn(directory), std::set<std::string>{"model.n3dmm"});
  EXPECT_NO_THROW(loadCheckpoint(path));

  // A parent that is a regular file cannot hold the temporary file, whoever runs the test.
  const fs::path blocker = directory / "not_a_directory";
  writeFileAtomically(blocker, [](std::ostream& out) { out << "plain file"; });
  EXPECT_THROW(saveCheckpoint(blocker / "model.n3dmm", replacement), std::runtime_error);
  EXPECT_EQ(readFileBytes(blocker), "plain file");
  EXPECT_EQ(filesIn(directory), (std::set<std::string>{"model.n3dmm", "not_a_directory"}));
  fs::remove_all(directory);
}

TEST(Checkpoint, RandomContentMutationsAreRefusedOrLoadNeverCrash) {
  // What a fuzzer reaches once it fixes up the checksum: the content layer's own checks.
  const std::string file = encodeCheckpoint(makeCheckpoint(tinyRecipe()), "tiny").toBytes();
  Random random(17);
  size_t refused = 0;
  const int trials = 3000;
  for (int trial = 0; trial < trials; ++trial) {
    std::string mutated = file;
    const size_t at = kArchiveHeaderSize + random.below(mutated.size() - kArchiveHeaderSize);
    if (random.below(2) == 0) {
      mutated[at] = static_cast<char>(random.below(256));
    } else {
      std::memset(&mutated[at], 0xff, std::min<size_t>(4, mutated.size() - at));
    }
    const uint64_t checksum =
        archiveChecksum(mutated.data() + kArchiveHeaderSize, mutated.size() - kArchiveHeaderSize);
    std::memcpy(&mutated[32], &checksum, sizeof(checksum));
    try {
      decodeCheckpoint(ArchiveReader::fromBytes(mutated, "fuzz"));
    } catch (const std::runtime_error&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0u);
  EXPECT_LT(refused, static_cast<size_t>(trials));
}

TEST(Checkpoint, DefaultSizedModelLoadsWellWithinBudget) {
  Recipe recipe;
  recipe.templateMesh = sphereMesh(71, 72, 90.0f);  // 5042 vertices
  recipe.factors = {4, 4, 4, 4};
  recipe.preset = "simple";
  recipe.latentSize = 16;
  recipe.sampleCount = 32;
  recipe.pcaComponents = 16;
  recipe.generator = false;
  Checkpoint checkpoint = makeCheckpoint(recipe);
  int64_t parameters = 0;
  for (const auto& [name, tensor] : checkpoint.autoencoder->weights) {
    if (tensor.scalar_type() == torch::kFloat || tensor.scalar_type() == torch::kDouble)
      parameters += tensor.numel();
  }
  // Adam keeps two moments per parameter.
  checkpoint.autoencoder->training.optimizerState.assign(static_cast<size_t>(parameters) * 8 + 2000, 'a');
  ASSERT_EQ(checkpoint.hierarchy.levels.size(), 5u);
  ASSERT_GT(parameters, 35000);

  const fs::path directory = scratchDirectory("speed");
  const fs::path path = directory / "default.n3dmm";
  const auto saveStart = std::chrono::steady_clock::now();
  saveCheckpoint(path, checkpoint);
  const double saveMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - saveStart).count();
  const auto fileBytes = static_cast<double>(fs::file_size(path));
  double bestMs = std::numeric_limits<double>::infinity();
  Checkpoint loaded;
  for (int run = 0; run < 5; ++run) {  // the loading thread's CPU time: load elsewhere does not inflate it
    const double start = n3dmm::testing::threadCpuSeconds();
    loaded = loadCheckpoint(path);
    bestMs = std::min(bestMs, 1000 * (n3dmm::testing::threadCpuSeconds() - start));
  }
  std::printf(
      "[ checkpoint ] %zu vertices, %zu levels, %lld parameters, 32 samples, PCA d=16: %.2f MB, "
      "save %.1f ms, load %.1f ms (best of 5)\n",
      checkpoint.templateMesh.vertexCount(), checkpoint.hierarchy.levels.size(),
      static_cast<long long>(parameters), fileBytes / 1e6, saveMs, bestMs);
  RecordProperty("file_bytes", static_cast<int>(fileBytes));
  RecordProperty("load_microseconds", static_cast<int>(bestMs * 1000));
  EXPECT_LE(bestMs, 200.0);
  EXPECT_GT(fileBytes, 1e6);
  EXPECT_LT(fileBytes, 6e6);
  expectSameCheckpoint(checkpoint, loaded);
  fs::remove_all(directory);
}

}  // namespace
}  // namespace n3dmm

namespace n3dmm {
namespace {

TEST(Checkpoint, ALatentMixtureRoundTripsAndABadOneIsNamed) {
  Checkpoint checkpoint = makeCheckpoint(smallRecipe());
  const int64_t d = checkpoint.autoencoder->architecture.latentSize;
  EXPECT_FALSE(checkpoint.autoencoder->latentMixture) << "files before mixtures have none";
  torch::manual_seed(3);
  const torch::Tensor codes = torch::cat({torch::randn({60, d}, torch::kFloat64) - 3,
                                          torch::randn({60, d}, torch::kFloat64) + 3});
  checkpoint.autoencoder->latentMixture = fitGaussianMixture(codes, 2);
  const Checkpoint loaded =
      decodeCheckpoint(ArchiveReader::fromBytes(encodeCheckpoint(checkpoint, "mixture").toBytes(), "mixture"));
  ASSERT_TRUE(loaded.autoencoder->latentMixture);
  const LatentMixture& mixture = *loaded.autoencoder->latentMixture;
  EXPECT_TRUE(torch::equal(mixture.weights, checkpoint.autoencoder->latentMixture->weights));
  EXPECT_TRUE(torch::equal(mixture.means, checkpoint.autoencoder->latentMixture->means));
  EXPECT_TRUE(torch::equal(mixture.covariances, checkpoint.autoencoder->latentMixture->covariances));
  EXPECT_TRUE(
      torch::equal(mixtureSamples(mixture, 5, 9), mixtureSamples(*checkpoint.autoencoder->latentMixture, 5, 9)));

  const auto writeError = [&](const LatentMixture& bad) {
    Checkpoint edited = checkpoint;
    edited.autoencoder->latentMixture = bad;
    try {
      encodeCheckpoint(edited, "bad.n3dmm");
    } catch (const std::runtime_error& error) {
      return std::string(error.what());
    }
    return std::string("(accepted)");
  };
  LatentMixture indefinite = *checkpoint.autoencoder->latentMixture;
  indefinite.covariances = indefinite.covariances.clone();
  indefinite.covariances[1] *= -1;
  EXPECT_EQ(writeError(indefinite),
            "bad.n3dmm: section 'autoencoder/latent/mixture': covariance 1 is not positive definite");
  LatentMixture unnormalised = *checkpoint.autoencoder->latentMixture;
  unnormalised.weights = torch::tensor({0.5, 0.6}, torch::kFloat64);
  EXPECT_EQ(
      writeError(unnormalised).rfind("bad.n3dmm: section 'autoencoder/latent/mixture': the weights sum to 1.1", 0),
      0u);
  LatentMixture misShaped = *checkpoint.autoencoder->latentMixture;
  misShaped.means = misShaped.means.slice(1, 0, d - 1);
  EXPECT_EQ(writeError(misShaped),
            "bad.n3dmm: section 'autoencoder/latent/mixture': expected means of shape (2, " + std::to_string(d) + ")");
}

TEST(Checkpoint, ALatentGanRoundTripsAndABadOneIsNamed) {
  Checkpoint checkpoint = makeCheckpoint(smallRecipe());
  const int64_t d = checkpoint.autoencoder->architecture.latentSize;
  EXPECT_FALSE(checkpoint.autoencoder->latentGan) << "files before latent GANs have none";
  torch::manual_seed(4);
  LatentGanOptions options;
  options.width = 16;
  options.steps = 20;
  checkpoint.autoencoder->latentGan = trainLatentGan(torch::randn({40, d}, torch::kFloat64), options);
  const Checkpoint loaded =
      decodeCheckpoint(ArchiveReader::fromBytes(encodeCheckpoint(checkpoint, "gan").toBytes(), "gan"));
  ASSERT_TRUE(loaded.autoencoder->latentGan);
  const LatentGan& gan = *loaded.autoencoder->latentGan;
  ASSERT_EQ(gan.weights.size(), 3u);
  EXPECT_TRUE(torch::equal(latentGanSamples(gan, 5, 9), latentGanSamples(*checkpoint.autoencoder->latentGan, 5, 9)));

  Checkpoint broken = checkpoint;
  broken.autoencoder->latentGan->weights[2] = torch::zeros({d + 1, 16});
  broken.autoencoder->latentGan->biases[2] = torch::zeros({d + 1});
  try {
    encodeCheckpoint(broken, "bad.n3dmm");
    ADD_FAILURE() << "a generator giving d + 1 values was written";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), "bad.n3dmm: section 'autoencoder/latent/gan': the last layer gives " +
                                             std::to_string(d + 1) + " values, the latent size is " +
                                             std::to_string(d));
  }
}

}  // namespace
}  // namespace n3dmm
