#include "model/training/gan_trainer.h"

#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "model/core/random.h"
#include "model/geometry/hierarchy_spirals.h"
#include "model/nn/memory_tuning.h"
#include "model/latent/latent_sampling.h"
#include "model/inference/mesh_generator.h"
#include "model/inference/morphable_model.h"
#include "model/metrics/sample_metrics.h"

namespace n3dmm {
namespace {

constexpr int64_t kEvaluationBatch = 64;

// Every random draw is keyed by (seed, purpose, index) rather than taken from a running stream, so a run
// resumed at any step draws exactly what the uninterrupted run would have.
enum class Stream : uint64_t {
  CriticCodes = 1,
  Interpolation,
  GeneratorCodes,
  ValidationCodes,
  EstimateCodes
};

uint64_t streamSeed(uint64_t seed, Stream purpose, uint64_t index) {
  Random random(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(purpose) * 0xBF58476D1CE4E5B9ull +
                index);
  return random.nextU64();
}

std::vector<int64_t> epochOrder(size_t count, uint64_t seed, int64_t epoch) {
  std::vector<int64_t> order(count);
  std::iota(order.begin(), order.end(), 0);
  Random random(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(epoch) + 1);
  random.shuffle(order);
  return order;
}

void setLearningRate(torch::optim::Adam& optimizer, double rate) {
  for (auto& group : optimizer.param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(rate);
}

void writeOptimizer(torch::serialize::OutputArchive& archive, const std::string& key,
                    torch::optim::Adam& optimizer) {
  torch::serialize::OutputArchive inner;
  optimizer.save(inner);
  archive.write(key, inner);
}

void readOptimizer(torch::serialize::InputArchive& archive, const std::string& key,
                   torch::optim::Adam& optimizer) {
  torch::serialize::InputArchive inner;
  archive.read(key, inner);
  optimizer.load(inner);
}

// The options that shape a run, stored with its state so that a resumed run keeps training the same way
// (the epoch count is the caller's: it is the new total).
std::vector<double> optionValues(const GanOptions& options) {
  return {static_cast<double>(options.batchSize),
          static_cast<double>(options.criticSteps),
          static_cast<double>(options.criticWarmupSteps),
          options.gradientPenalty,
          options.learningRate,
          options.generatorLearningRate,
          options.beta1,
          options.beta2,
          static_cast<double>(options.validationSamples),
          options.criticInDataUnits ? 1.0 : 0.0,
          static_cast<double>(options.minibatchGroup),
          static_cast<double>(options.packing),
          options.generatorAverage};
}

void setOptionValues(GanOptions& options, const torch::Tensor& values) {
  // Runs saved before the minibatch group (10 values), the packing (11) or the generator average (12)
  // existed had them off.
  if (values.dim() != 1 || values.size(0) < 10 || values.size(0) > 13) {
    throw std::runtime_error("GAN resume state: 'options' holds " + std::to_string(values.numel()) +
                             " values, expected 13");
  }
  const torch::Tensor v = values.to(torch::kFloat64).contiguous();
  const double* x = v.data_ptr<double>();
  options.batchSize = static_cast<int>(x[0]);
  options.criticSteps = static_cast<int>(x[1]);
  options.criticWarmupSteps = static_cast<int>(x[2]);
  options.gradientPenalty = x[3];
  options.learningRate = x[4];
  options.generatorLearningRate = x[5];
  options.beta1 = x[6];
  options.beta2 = x[7];
  options.validationSamples = static_cast<int>(x[8]);
  options.criticInDataUnits = x[9] != 0;
  options.minibatchGroup = values.size(0) > 10 ? static_cast<int>(x[10]) : 0;
  options.packing = values.size(0) > 11 ? static_cast<int>(x[11]) : 1;
  options.generatorAverage = values.size(0) > 12 ? x[12] : 0.0;
}

// Copies of the module's parameters, named with the prefix.
void appendCopies(NamedTensors& weights, const torch::nn::Module& module, const std::string& prefix) {
  for (const auto& item : module.named_parameters()) {
    weights.emplace_back(prefix + item.key(), item.value().detach().clone());
  }
}

void writeWeights(torch::serialize::OutputArchive& archive, const std::string& key, const NamedTensors& weights) {
  torch::serialize::OutputArchive inner;
  for (const auto& [name, value] : weights) inner.write(name, value);
  archive.write(key, inner);
}

// The stored tensors of like's names; throws naming the first one whose shape is not like's.
NamedTensors readWeights(torch::serialize::InputArchive& stored, const NamedTensors& like, const std::string& what) {
  NamedTensors weights;
  for (const auto& [name, value] : like) {
    torch::Tensor tensor;
    stored.read(name, tensor);
    if (tensor.sizes() != value.sizes()) {
      throw std::runtime_error("GAN resume state: " + what + " '" + name + "' does not fit the architecture");
    }
    weights.emplace_back(name, tensor);
  }
  return weights;
}

// Parameters of a module excluded from autograd for a scope: the generator step needs the critic's input
// gradient only, not its weights' (a third of the backward pass).
class FrozenParameters {
 public:
  explicit FrozenParameters(torch::nn::Module& module) : parameters_(module.parameters()) {
    for (auto& p : parameters_) p.set_requires_grad(false);
  }
  ~FrozenParameters() {
    for (auto& p : parameters_) p.set_requires_grad(true);
  }
  FrozenParameters(const FrozenParameters&) = delete;
  FrozenParameters& operator=(const FrozenParameters&) = delete;

 private:
  std::vector<torch::Tensor> parameters_;
};

void validate(const GanOptions& options) {
  if (options.batchSize < 1)
    throw std::invalid_argument("batch size: expected >= 1, got " + std::to_string(options.batchSize));
  if (options.criticSteps < 1) {
    throw std::invalid_argument("critic steps: expected >= 1, got " + std::to_string(options.criticSteps));
  }
  if (options.criticWarmupSteps < 0) {
    throw std::invalid_argument("critic warm-up steps: expected >= 0, got " +
                                std::to_string(options.criticWarmupSteps));
  }
  if (!(options.gradientPenalty >= 0) || !(options.learningRate > 0) || !(options.generatorLearningRate >= 0) ||
      !(options.beta1 >= 0 && options.beta1 < 1) || !(options.beta2 >= 0 && options.beta2 < 1)) {
    throw std::invalid_argument(
        "GAN options: expected gradient penalty >= 0, learning rates > 0, betas in [0, 1)");
  }
  if (options.validationSamples < 2) throw std::invalid_argument("validation samples: expected >= 2");
  if (options.minibatchGroup < 0) throw std::invalid_argument("minibatch group: expected >= 0 (0: off)");
  if (options.packing < 1 || options.batchSize % options.packing != 0) {
    throw std::invalid_argument("packing: expected >= 1 (1: off) and a batch size (" +
                                std::to_string(options.batchSize) + ") of whole packs, got " +
                                std::to_string(options.packing));
  }
  if (!(options.generatorAverage >= 0 && options.generatorAverage < 1)) {
    throw std::invalid_argument("generator average: expected a decay in [0, 1) (0: off), got " +
                                std::to_string(options.generatorAverage));
  }
  if (options.epochs < 0) throw std::invalid_argument("epochs: expected >= 0 (0: until convergence)");
  options.convergence.validate();
}

}  // namespace

torch::Tensor packMeshes(const torch::Tensor& meshes, int64_t packing) {
  if (meshes.dim() != 3 || packing < 1 || meshes.size(0) % packing != 0) {
    throw std::invalid_argument("packMeshes: expected [B, V, C] meshes with B a multiple of " +
                                std::to_string(packing) + ", got " + c10::str(meshes.sizes()));
  }
  if (packing == 1) return meshes;
  const int64_t packs = meshes.size(0) / packing, vertices = meshes.size(1), channels = meshes.size(2);
  return meshes.reshape({packs, packing, vertices, channels}).permute({0, 2, 1, 3}).reshape(
      {packs, vertices, packing * channels});
}

GanTrainer::GanTrainer(const Dataset& dataset, const Architecture& architecture, const GanOptions& options,
                       const SharedStructure* shared)
    : dataset_(dataset), architecture_(architecture), options_(options) {
  architecture_.validate();
  tuneAllocatorForTensors();  // else every step maps its multi-MB temporaries afresh and faults them in
  validate(options_);
  if (dataset.train.count == 0) throw std::invalid_argument("the training split is empty");
  if (static_cast<int64_t>(dataset.train.count) < options_.packing) {
    throw std::invalid_argument("the training split holds " + std::to_string(dataset.train.count) +
                                " meshes, fewer than one pack of " + std::to_string(options_.packing));
  }
  if (shared) {
    if (shared->hierarchy.levels.size() != architecture_.levelCount()) {
      throw std::invalid_argument(
          "GAN architecture: expected " + std::to_string(shared->hierarchy.levels.size()) +
          " levels (the shared hierarchy's), got " + std::to_string(architecture_.levelCount()));
    }
    shared_ = *shared;
  } else {
    shared_.normalisation = Normalisation::fit(dataset.train, dataset.vertexCount());
    shared_.hierarchy = buildMeshHierarchy(dataset.templateMesh, architecture_.factors);
    HierarchySpiralOptions spiralOptions;
    spiralOptions.hops = architecture_.hops;
    spiralOptions.dilation = architecture_.dilation;
    shared_.spirals = buildHierarchySpirals(shared_.hierarchy, spiralOptions);
  }
  operators_ = buildMeshOperators(shared_.hierarchy, shared_.spirals);
  if (operators_.vertexCounts.front() != static_cast<int64_t>(dataset.vertexCount())) {
    throw std::invalid_argument("GAN: the hierarchy has " + std::to_string(operators_.vertexCounts.front()) +
                                " vertices, the dataset " + std::to_string(dataset.vertexCount()));
  }

  torch::manual_seed(options_.seed);
  generator_ = SpiralDecoder(architecture_, operators_);
  // No weight decay on either network: Gulrajani et al. use none, and on the critic it would fight the
  // gradient penalty.
  generatorOptimizer_ = std::make_unique<torch::optim::Adam>(
      generator_->parameters(),
      torch::optim::AdamOptions(generatorLearningRate()).betas({options_.beta1, options_.beta2}));
  buildCritic();
  // Built after the critic so that the critic's initial weights do not depend on whether there is one.
  averagedGenerator_ = SpiralDecoder(architecture_, operators_);
  for (auto& parameter : averagedGenerator_->parameters()) parameter.set_requires_grad(false);
  averagedGenerator_->eval();
  restartAverage();
  schedule_.learningRate = options_.learningRate;
  schedule_.seed = options_.seed;
  trainData_ = normalisedTensor(dataset.train);
  if (options_.criticInDataUnits) {
    const std::vector<float>& deviation = shared_.normalisation.std;
    torch::Tensor scale =
        torch::tensor(std::vector<double>(deviation.begin(), deviation.end()), torch::kFloat64);
    scale = scale / scale.square().mean().sqrt();
    criticScale_ = scale.to(torch::kFloat32).view({1, -1, 3});
  }
}

void GanTrainer::buildCritic() {
  critic_ = SpiralEncoder(architecture_, operators_, 1, options_.minibatchGroup, 3 * int64_t{options_.packing});
  criticOptimizer_ = std::make_unique<torch::optim::Adam>(
      critic_->parameters(), torch::optim::AdamOptions(options_.learningRate).betas({options_.beta1, options_.beta2}));
}

torch::Tensor GanTrainer::criticScores(const torch::Tensor& realInput, const torch::Tensor& fakeInput) {
  // Grouped, a batch that is not a whole number of groups would put real and generated meshes in one group.
  if (options_.minibatchGroup > 0) return torch::cat({criticOf(realInput), criticOf(fakeInput)}, 0);
  return criticOf(torch::cat({realInput, fakeInput}, 0));
}

torch::Tensor GanTrainer::criticOf(const torch::Tensor& inputs) {
  return critic_->forward(packMeshes(inputs, options_.packing));
}

int64_t GanTrainer::epochMeshCount() const {
  const auto count = static_cast<int64_t>(dataset_.train.count);
  return count - count % options_.packing;
}

torch::Tensor GanTrainer::criticInput(const torch::Tensor& normalised) const {
  return criticScale_.defined() ? normalised * criticScale_.to(normalised.scalar_type()) : normalised;
}

torch::Tensor GanTrainer::normalisedTensor(const MeshSet& meshes) const {
  const auto vertexCount = static_cast<int64_t>(dataset_.vertexCount());
  torch::Tensor data = torch::empty({static_cast<int64_t>(meshes.count), vertexCount, 3}, torch::kFloat32);
  std::copy(meshes.positions.begin(), meshes.positions.end(), data.data_ptr<float>());
  shared_.normalisation.normalise(data.data_ptr<float>(), meshes.count);
  return data;
}

double GanTrainer::generatorLearningRate() const {
  return options_.generatorLearningRate > 0 ? options_.generatorLearningRate : options_.learningRate;
}

bool GanTrainer::isGeneratorStep(int64_t globalStep) const {
  if (globalStep < options_.criticWarmupSteps) return false;
  return (globalStep - options_.criticWarmupSteps + 1) % options_.criticSteps == 0;
}

torch::Tensor GanTrainer::codes(int64_t count, uint64_t stream) const {
  return standardNormals(count, architecture_.latentSize, stream).to(torch::kFloat32);
}

NamedTensors GanTrainer::copyOfWeights() const {
  NamedTensors weights;
  appendCopies(weights, *generator_, kGeneratorPrefix);
  appendCopies(weights, *critic_, kCriticPrefix);
  return weights;
}

NamedTensors GanTrainer::sampledWeights() const {
  NamedTensors weights;
  appendCopies(weights, averaging() ? *averagedGenerator_ : *generator_, kGeneratorPrefix);
  appendCopies(weights, *critic_, kCriticPrefix);
  return weights;
}

NamedTensors GanTrainer::averageWeights() const {
  NamedTensors weights;
  if (averaging()) appendCopies(weights, *averagedGenerator_, kGeneratorPrefix);
  return weights;
}

void GanTrainer::loadAverage(const NamedTensors& weights) {
  if (!averaging()) return;
  torch::NoGradGuard noGrad;
  auto parameters = averagedGenerator_->named_parameters();
  for (const auto& [name, value] : withoutPrefix(weights, kGeneratorPrefix)) parameters[name].copy_(value);
}

void GanTrainer::restartAverage() {
  torch::NoGradGuard noGrad;
  const auto trained = generator_->parameters();
  const auto averaged = averagedGenerator_->parameters();
  for (size_t i = 0; i < trained.size(); ++i) averaged[i].copy_(trained[i]);
}

void GanTrainer::updateAverage(int64_t update) {
  if (!averaging()) return;
  const double n = static_cast<double>(update);
  const double decay = std::min(options_.generatorAverage, (1 + n) / (10 + n));
  torch::NoGradGuard noGrad;
  const auto trained = generator_->parameters();
  const auto averaged = averagedGenerator_->parameters();
  for (size_t i = 0; i < trained.size(); ++i) averaged[i].lerp_(trained[i], 1 - decay);
}

void GanTrainer::loadWeights(const NamedTensors& weights) {
  torch::NoGradGuard noGrad;
  auto generatorParameters = generator_->named_parameters();
  auto criticParameters = critic_->named_parameters();
  for (const auto& [name, value] : withoutPrefix(weights, kGeneratorPrefix))
    generatorParameters[name].copy_(value);
  for (const auto& [name, value] : withoutPrefix(weights, kCriticPrefix)) criticParameters[name].copy_(value);
}

void GanTrainer::initialiseGenerator(const AutoencoderPart& autoencoder) {
  const Architecture& from = autoencoder.architecture;
  if (from.decoderFilters != architecture_.decoderFilters || from.latentSize != architecture_.latentSize ||
      from.factors != architecture_.factors) {
    throw std::runtime_error(
        "generator initialisation: expected an autoencoder with the generator's decoder "
        "filters, latent size " +
        std::to_string(architecture_.latentSize) + " and factors, got latent size " +
        std::to_string(from.latentSize));
  }
  NamedTensors weights = withoutPrefix(autoencoder.weights, "decoder.");
  const torch::Tensor factor =
      gaussianFactor(autoencoder.latentStatistics.mean, autoencoder.latentStatistics.covariance);
  const torch::Tensor mean = autoencoder.latentStatistics.mean.detach().to(torch::kFloat64);
  torch::Tensor* inputWeight = nullptr;
  torch::Tensor* inputBias = nullptr;
  for (auto& [name, value] : weights) {
    if (name == "input.weight") inputWeight = &value;
    if (name == "input.bias") inputBias = &value;
  }
  if (!inputWeight || !inputBias || inputWeight->dim() != 2 ||
      inputWeight->size(1) != architecture_.latentSize) {
    throw std::runtime_error(
        "generator initialisation: the autoencoder's decoder.input weights are missing or "
        "mis-shaped");
  }
  const torch::Tensor w = inputWeight->to(torch::kFloat64);
  *inputBias = (inputBias->to(torch::kFloat64) + torch::matmul(w, mean)).to(torch::kFloat32);
  *inputWeight = torch::matmul(w, factor).to(torch::kFloat32);
  loadParameters(*generator_, weights, "autoencoder");
  restartAverage();
}

torch::Tensor GanTrainer::gradientPenalty(const torch::Tensor& criticInputs) {
  const torch::Tensor x = packMeshes(criticInputs.detach(), options_.packing).requires_grad_(true);
  const torch::Tensor scores = critic_->forward(x);
  const torch::Tensor gradient =
      torch::autograd::grad({scores.sum()}, {x}, {}, /*retain_graph=*/true, /*create_graph=*/true)[0];
  return (gradient.flatten(1).norm(2, 1) - 1).square().mean();
}

void GanTrainer::distribute(ProcessGroup& group) {
  parallel_ = DataParallel(&group);
  parallel_.requireSameOnEveryRank(trainingDataFingerprint(dataset_), "training data");
  std::vector<torch::Tensor> parameters = generator_->parameters();
  for (const torch::Tensor& parameter : critic_->parameters()) parameters.push_back(parameter);
  parallel_.broadcastParameters(parameters, "the initial weights");
  restartAverage();
}

bool GanTrainer::criticStep(const torch::Tensor& real, const BatchShard& shard, int64_t globalCount,
                            bool& stopRequested, double& wasserstein, double& loss) {
  const auto step = static_cast<uint64_t>(schedule_.globalStep);
  criticOptimizer_->zero_grad();
  std::vector<double> values{0.0, 0.0};  // this shard's share of the loss and of the Wasserstein estimate
  if (shard.count() > 0) {
    // The global batch's codes and interpolation weights, of which this rank takes its shard's rows.
    const int64_t count = shard.count();
    torch::Tensor fake;
    {
      torch::NoGradGuard noGrad;
      const torch::Tensor z = codes(globalCount, streamSeed(options_.seed, Stream::CriticCodes, step));
      fake = generator_->forward(z.slice(0, shard.begin, shard.end));
    }
    // One uniform interpolation weight per mesh, as Gulrajani et al. sample them.
    std::vector<float> weights(static_cast<size_t>(globalCount));
    Random random(streamSeed(options_.seed, Stream::Interpolation, step));
    for (float& weight : weights) weight = static_cast<float>(random.uniform());
    const torch::Tensor epsilon =
        torch::tensor(std::vector<float>(weights.begin() + shard.begin, weights.begin() + shard.end))
            .view({count, 1, 1});
    const torch::Tensor realInput = criticInput(real), fakeInput = criticInput(fake);
    const torch::Tensor scores = criticScores(realInput, fakeInput);
    const int64_t realScores = count / options_.packing;
    const torch::Tensor realScore = scores.slice(0, 0, realScores).mean();
    const torch::Tensor fakeScore = scores.slice(0, realScores).mean();
    const torch::Tensor interpolated = epsilon * realInput + (1 - epsilon) * fakeInput;
    const double share = batchShare(shard, globalCount);
    const torch::Tensor value =
        (fakeScore - realScore + options_.gradientPenalty * gradientPenalty(interpolated)) * share;
    values[0] = value.item<double>();
    values[1] = (realScore - fakeScore).item<double>() * share;
    if (std::isfinite(values[0])) value.backward();
  }
  stopRequested = parallel_.sumGradients(critic_->parameters(), values, stopRequested,
                                         "the critic gradients of step " + std::to_string(schedule_.globalStep + 1));
  loss = values[0];
  wasserstein = values[1];
  if (!std::isfinite(loss)) {
    wasserstein = loss;
    return false;
  }
  criticOptimizer_->step();
  return true;
}

bool GanTrainer::generatorStep(double& loss) {
  const auto step = static_cast<uint64_t>(schedule_.globalStep);
  generatorOptimizer_->zero_grad();
  const BatchShard shard = parallel_.shard(0, options_.batchSize, shardGranularity());
  std::vector<double> values{0.0};
  if (shard.count() > 0) {
    const FrozenParameters frozen(*critic_);
    const torch::Tensor z = codes(options_.batchSize, streamSeed(options_.seed, Stream::GeneratorCodes, step));
    const torch::Tensor fake = generator_->forward(z.slice(0, shard.begin, shard.end));
    const torch::Tensor value = -criticOf(criticInput(fake)).mean() * batchShare(shard, options_.batchSize);
    values[0] = value.item<double>();
    if (std::isfinite(values[0])) value.backward();
  }
  parallel_.sumGradients(generator_->parameters(), values, /*stopRequested=*/false,
                         "the generator gradients of step " + std::to_string(schedule_.globalStep + 1));
  loss = values[0];
  if (!std::isfinite(loss)) return false;
  generatorOptimizer_->step();
  updateAverage((schedule_.globalStep - options_.criticWarmupSteps + 1) / options_.criticSteps);
  return true;
}

double GanTrainer::wassersteinEstimate(int64_t count) {
  c10::InferenceMode inference;
  const int64_t packing = options_.packing, batch = kEvaluationBatch - kEvaluationBatch % packing;
  const int64_t n = std::min<int64_t>(count, trainData_.size(0)) / packing * packing;
  double realSum = 0, fakeSum = 0;
  const torch::Tensor z = codes(n, streamSeed(options_.seed, Stream::EstimateCodes, 0));
  for (int64_t begin = 0; begin < n; begin += batch) {
    const int64_t end = std::min(n, begin + batch);
    realSum += criticOf(criticInput(trainData_.slice(0, begin, end))).sum().item<double>();
    fakeSum += criticOf(criticInput(generator_->forward(z.slice(0, begin, end)))).sum().item<double>();
  }
  return (realSum - fakeSum) / static_cast<double>(n / packing);
}

std::vector<float> GanTrainer::generate(int64_t count, uint64_t seed) {
  c10::InferenceMode inference;
  const torch::Tensor z = codes(count, seed);
  const auto v = static_cast<int64_t>(dataset_.vertexCount());
  std::vector<float> out(static_cast<size_t>(count * v * 3));
  for (int64_t begin = 0; begin < count; begin += kEvaluationBatch) {
    const int64_t end = std::min(count, begin + kEvaluationBatch);
    const torch::Tensor x = sampledGenerator()->forward(z.slice(0, begin, end)).contiguous();
    std::copy_n(x.data_ptr<float>(), x.numel(), out.begin() + begin * v * 3);
  }
  shared_.normalisation.denormalise(out.data(), static_cast<size_t>(count));
  return out;
}

SampleMetrics GanTrainer::sampleQuality(const MeshSet& meshes) {
  if (meshes.count == 0) throw std::invalid_argument("sampleQuality: no meshes to compare with");
  // Equal-sized sets, so that 0.5 is the 1-NN accuracy of a generator that matches the data.
  const auto count = static_cast<int64_t>(std::min<size_t>(static_cast<size_t>(options_.validationSamples),
                                                           meshes.count));
  std::vector<float> samples = generate(count, streamSeed(options_.seed, Stream::ValidationCodes, 0));
  const size_t v = dataset_.vertexCount();
  std::vector<float> reference;
  reference.reserve(static_cast<size_t>(count) * v * 3);
  for (int64_t k = 0; k < count; ++k) {
    const float* mesh = meshes.mesh(static_cast<size_t>(k) * meshes.count / static_cast<size_t>(count), v);
    reference.insert(reference.end(), mesh, mesh + v * 3);
  }
  const auto vertices = static_cast<int64_t>(v);
  return sampleMetrics(torch::from_blob(samples.data(), {count, vertices, 3}),
                       torch::from_blob(reference.data(), {count, vertices, 3}));
}

std::string GanTrainer::nonFiniteLossMessage(double estimate, double generatorLoss) const {
  std::ostringstream message;
  message << "training stopped: the " << (std::isfinite(estimate) ? "generator" : "critic") << " loss became "
          << (std::isfinite(estimate) ? generatorLoss : estimate) << " at epoch " << schedule_.epoch + 1 << ", step "
          << schedule_.stepInEpoch + 1 << "; the weights of the last finished epoch were kept (try a lower --lr)";
  return message.str();
}

double GanTrainer::endEpoch(const MeshSet& validation, double trainLoss) {
  generator_->eval();
  critic_->eval();
  if (parallel_.isRoot()) lastValidation_ = sampleQuality(validation);
  const double validationAccuracy = parallel_.fromRoot(
      lastValidation_.nearestNeighbourAccuracy, "the validation of epoch " + std::to_string(schedule_.epoch + 1));
  generator_->train();
  critic_->train();
  schedule_.trainLossPerEpoch.push_back(trainLoss);
  schedule_.validationErrorPerEpoch.push_back(validationAccuracy);
  // 1-NN accuracy weighs quality and diversity together; MMD alone would favour a generator collapsed
  // near the mean shape, coverage alone a noisy one.
  if (schedule_.bestValidationError < 0 ||
      std::abs(validationAccuracy - 0.5) < std::abs(schedule_.bestValidationError - 0.5)) {
    schedule_.bestValidationError = validationAccuracy;
    schedule_.bestEpoch = schedule_.epoch;
    bestWeights_ = sampledWeights();
  }
  assessConvergence();
  return validationAccuracy;
}

TrainingOutcome GanTrainer::run(const std::atomic<bool>& cancel,
                                const std::function<void(const TrainingProgress&)>& onProgress,
                                int untilEpoch) {
  const int64_t trainCount = epochMeshCount();
  const int64_t stepsPerEpoch = this->stepsPerEpoch();
  const MeshSet& validation = dataset_.validation.count > 0 ? dataset_.validation : dataset_.train;
  auto lastGoodWeights = copyOfWeights();
  auto lastGoodAverage = averageWeights();
  const auto started = std::chrono::steady_clock::now();
  const double secondsBefore = schedule_.secondsTrained;
  const int64_t stepsBefore = schedule_.globalStep;
  generator_->train();
  critic_->train();
  setLearningRate(*generatorOptimizer_, generatorLearningRate());
  setLearningRate(*criticOptimizer_, options_.learningRate);

  // Running sums of the epoch so far; an epoch resumed mid-way restarts them (the schedule keeps per-epoch
  // means only).
  double estimateSum = 0, generatorLoss = 0;
  int64_t estimateCount = 0;
  assessConvergence();
  bool stopAgreed = false;  // distributed: some rank was asked to stop during the last step
  for (; !finished() && (untilEpoch < 0 || schedule_.epoch < untilEpoch); ++schedule_.epoch) {
    const int64_t runLength = runEpochs(options_.epochs, convergence_);
    const std::vector<int64_t> order = epochOrder(dataset_.train.count, options_.seed, schedule_.epoch);
    const torch::Tensor orderTensor = torch::tensor(order, torch::kInt64);
    TrainingProgress progress;
    for (; schedule_.stepInEpoch < stepsPerEpoch; ++schedule_.stepInEpoch) {
      if (stopAgreed || (!parallel_.active() && cancel.load())) return TrainingOutcome::Cancelled;
      const int64_t begin = schedule_.stepInEpoch * options_.batchSize;
      const int64_t end = std::min(trainCount, begin + options_.batchSize);
      const BatchShard shard = parallel_.shard(begin, end, shardGranularity());
      const torch::Tensor batch = trainData_.index_select(0, orderTensor.slice(0, shard.begin, shard.end));
      double estimate = 0, criticLoss = 0;
      stopAgreed = cancel.load();
      bool finite = criticStep(batch, BatchShard{shard.begin - begin, shard.end - begin}, end - begin, stopAgreed,
                               estimate, criticLoss);
      if (finite && isGeneratorStep(schedule_.globalStep)) finite = generatorStep(generatorLoss);
      if (!finite) {
        loadWeights(lastGoodWeights);
        loadAverage(lastGoodAverage);
        lastError_ = nonFiniteLossMessage(estimate, generatorLoss);
        return TrainingOutcome::NonFinite;
      }
      estimateSum += estimate;
      ++estimateCount;
      ++schedule_.globalStep;

      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      schedule_.secondsTrained = secondsBefore + elapsed;
      progress = stepProgress(schedule_, runLength, stepsPerEpoch, options_.epochs == 0, elapsed, stepsBefore,
                              options_.batchSize);
      progress.trainLoss = estimateSum / static_cast<double>(estimateCount);
      progress.criticLoss = criticLoss;
      progress.generatorLoss = generatorLoss;
      if (onProgress) onProgress(progress);
    }

    const double validationAccuracy =
        endEpoch(validation, estimateCount > 0 ? estimateSum / static_cast<double>(estimateCount) : 0.0);
    lastGoodWeights = copyOfWeights();
    lastGoodAverage = averageWeights();
    if (onProgress) {
      progress.epochs = static_cast<int>(runEpochs(options_.epochs, convergence_));
      progress.stepInEpoch = stepsPerEpoch;
      progress.trainLoss = schedule_.trainLossPerEpoch.back();
      progress.validationError = validationAccuracy;
      progress.epochFinished = true;
      onProgress(progress);
    }
    schedule_.stepInEpoch = 0;
    estimateSum = 0;
    estimateCount = 0;
  }
  generator_->eval();
  critic_->eval();
  return TrainingOutcome::Finished;
}

int64_t GanTrainer::stepsPerEpoch() const {
  return (epochMeshCount() + options_.batchSize - 1) / options_.batchSize;
}

void GanTrainer::assessConvergence() {
  // The best epoch is the one whose 1-NN accuracy is nearest 0.5 (see run()).
  std::vector<double> scores;
  scores.reserve(schedule_.validationErrorPerEpoch.size());
  for (double accuracy : schedule_.validationErrorPerEpoch) scores.push_back(std::abs(accuracy - 0.5));
  convergence_ = n3dmm::assessConvergence(options_.convergence, scores, stepsPerEpoch());
}

bool GanTrainer::finished() const {
  return runFinished(options_.epochs, schedule_.epoch, convergence_);
}

std::string GanTrainer::stopReason() const {
  return runStopReason(options_.epochs, schedule_.epoch, convergence_);
}

TrainingState GanTrainer::trainingState() {
  torch::serialize::OutputArchive archive;
  writeOptimizer(archive, "generator_optimizer", *generatorOptimizer_);
  writeOptimizer(archive, "critic_optimizer", *criticOptimizer_);
  archive.write("options", torch::tensor(optionValues(options_), torch::kFloat64));
  writeWeights(archive, "current", copyOfWeights());
  writeWeights(archive, "best", bestWeights_);
  if (averaging()) writeWeights(archive, "average", averageWeights());
  std::ostringstream stream;
  archive.save_to(stream);
  TrainingState state = schedule_;
  state.optimizerState = stream.str();
  return state;
}

void GanTrainer::resumeFrom(const TrainingState& state) {
  if (state.optimizerState.empty())
    throw std::runtime_error("the generator part holds no optimiser state to resume from");
  std::istringstream stream(state.optimizerState);
  torch::serialize::InputArchive archive;
  archive.load_from(stream);
  torch::Tensor storedOptions;
  if (archive.try_read("options", storedOptions)) {
    GanOptions options = options_;
    setOptionValues(options, storedOptions);
    options.seed = state.seed;
    validate(options);
    const bool otherCritic = options.minibatchGroup != options_.minibatchGroup || options.packing != options_.packing;
    options_ = options;
    if (otherCritic) buildCritic();  // its weights and optimiser come from the state below
  }
  readOptimizer(archive, "generator_optimizer", *generatorOptimizer_);
  readOptimizer(archive, "critic_optimizer", *criticOptimizer_);
  torch::serialize::InputArchive current;
  archive.read("current", current);
  torch::serialize::InputArchive best;
  archive.read("best", best);
  const NamedTensors layout = copyOfWeights();
  bestWeights_.clear();
  for (const auto& [name, value] : layout) {
    torch::Tensor bestValue;
    if (best.try_read(name, bestValue)) bestWeights_.emplace_back(name, bestValue);
  }
  loadWeights(readWeights(current, layout, "weight"));
  restartAverage();  // runs without an average, or saved before it existed
  torch::serialize::InputArchive average;
  if (averaging() && archive.try_read("average", average)) {
    loadAverage(readWeights(average, averageWeights(), "averaged weight"));
  }
  schedule_ = state;
  schedule_.optimizerState.clear();
  options_.seed = state.seed;
  assessConvergence();
}

GeneratorPart GanTrainer::generatorPart(bool bestEpoch) {
  GeneratorPart part;
  part.architecture = architecture_;
  part.weights = bestEpoch ? bestOrCurrentWeights() : currentWeights();
  part.training = trainingState();
  part.prior.kind = "normal";
  part.prior.mean = torch::zeros({architecture_.latentSize}, torch::kFloat32);
  part.prior.scale = torch::ones({architecture_.latentSize}, torch::kFloat32);
  return part;
}

}  // namespace n3dmm
