#include "model/training/autoencoder_trainer.h"

#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "model/core/random.h"
#include "model/geometry/hierarchy_spirals.h"
#include "model/nn/memory_tuning.h"
#include "model/metrics/reconstruction_error.h"

namespace n3dmm {
namespace {

constexpr int64_t kEvaluationBatch = 64;

// Each epoch's order depends only on the seed and the epoch, so a resumed run sees the same batches.
std::vector<int64_t> epochOrder(size_t count, uint64_t seed, int epoch) {
  std::vector<int64_t> order(count);
  std::iota(order.begin(), order.end(), 0);
  Random random(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(epoch) + 1);
  random.shuffle(order);
  return order;
}

}  // namespace

AutoencoderTrainer::AutoencoderTrainer(const Dataset& dataset, const Architecture& architecture,
                                       const TrainingOptions& options)
    : dataset_(dataset), architecture_(architecture), options_(options) {
  architecture_.validate();
  options_.convergence.validate();
  if (options_.batchSize < 1) throw std::invalid_argument("batch size must be >= 1");
  tuneAllocatorForTensors();  // else every step maps its multi-MB temporaries afresh and faults them in
  if (options_.epochs < 0) throw std::invalid_argument("epochs: expected >= 0 (0: until convergence)");
  if (dataset.train.count == 0) throw std::invalid_argument("the training split is empty");
  normalisation_ = Normalisation::fit(dataset.train, dataset.vertexCount());
  hierarchy_ = buildMeshHierarchy(dataset.templateMesh, architecture_.factors);
  HierarchySpiralOptions spiralOptions;
  spiralOptions.hops = architecture_.hops;
  spiralOptions.dilation = architecture_.dilation;
  spirals_ = buildHierarchySpirals(hierarchy_, spiralOptions);
  operators_ = buildMeshOperators(hierarchy_, spirals_);
  if (options_.spiralOrder != SpiralOrder::Fixed) {
    orderSampler_ = std::make_unique<SpiralOrderSampler>(hierarchy_, spirals_, architecture_);
  }

  torch::manual_seed(options_.seed);
  network_ = SpiralAutoencoder(architecture_, operators_);
  optimizer_ = std::make_unique<torch::optim::Adam>(
      network_->parameters(), torch::optim::AdamOptions(options_.learningRate).weight_decay(options_.weightDecay));
  schedule_.learningRate = options_.learningRate;
  schedule_.seed = options_.seed;
  trainData_ = normalisedTensor(dataset.train);
}

torch::Tensor AutoencoderTrainer::normalisedTensor(const MeshSet& meshes) const {
  const auto vertexCount = static_cast<int64_t>(dataset_.vertexCount());
  torch::Tensor data = torch::empty({static_cast<int64_t>(meshes.count), vertexCount, 3}, torch::kFloat32);
  std::copy(meshes.positions.begin(), meshes.positions.end(), data.data_ptr<float>());
  normalisation_.normalise(data.data_ptr<float>(), meshes.count);
  return data;
}

void AutoencoderTrainer::setLearningRate(double rate) {
  for (auto& group : optimizer_->param_groups()) {
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(rate);
  }
}

NamedTensors AutoencoderTrainer::copyOfWeights() const {
  NamedTensors weights;
  for (const auto& item : network_->named_parameters()) weights.emplace_back(item.key(), item.value().detach().clone());
  return weights;
}

void AutoencoderTrainer::loadWeights(const NamedTensors& weights) {
  torch::NoGradGuard noGrad;
  auto parameters = network_->named_parameters();
  for (const auto& [name, value] : weights) parameters[name].copy_(value);
}

void AutoencoderTrainer::restoreBestWeights() {
  if (!bestWeights_.empty()) loadWeights(bestWeights_);
}

std::vector<float> AutoencoderTrainer::reconstruct(const MeshSet& meshes) {
  c10::InferenceMode inference;
  const torch::Tensor data = normalisedTensor(meshes);
  std::vector<float> out(meshes.positions.size());
  const auto count = static_cast<int64_t>(meshes.count);
  for (int64_t begin = 0; begin < count; begin += kEvaluationBatch) {
    const int64_t end = std::min(count, begin + kEvaluationBatch);
    const torch::Tensor decoded = network_->forward(data.slice(0, begin, end)).contiguous();
    std::copy_n(decoded.data_ptr<float>(), decoded.numel(),
                out.begin() + static_cast<std::ptrdiff_t>(begin * decoded.size(1) * 3));
  }
  normalisation_.denormalise(out.data(), meshes.count);
  return out;
}

double AutoencoderTrainer::meanError(const MeshSet& meshes) {
  if (meshes.count == 0) return -1;
  const std::vector<float> reconstruction = reconstruct(meshes);
  return reconstructionErrors(meshes.positions.data(), reconstruction.data(), meshes.count, dataset_.vertexCount())
      .mean;
}

void AutoencoderTrainer::distribute(ProcessGroup& group) {
  parallel_ = DataParallel(&group);
  parallel_.requireSameOnEveryRank(trainingDataFingerprint(dataset_), "training data");
  parallel_.broadcastParameters(network_->parameters(), "the initial weights");
}

StepResult AutoencoderTrainer::trainStep(const std::vector<int64_t>& order, const torch::Tensor& orderTensor,
                                         const BatchShard& shard, int64_t globalCount, bool stopRequested) {
  optimizer_->zero_grad();
  double lossValue = 0;
  // The shard in near-equal groups of at most samplesPerGroup(), each forward and backward on its own: the
  // gradients add up to the shard's, and a group's temporaries stay small (1.7x faster a step at 16).
  // The global batch's mean loss is the sum of each group's mean weighted by its share.
  for (const auto& [begin, end] : sampleGroups(shard.begin, shard.end, network_->samplesPerGroup())) {
    const torch::Tensor batch = trainData_.index_select(0, orderTensor.slice(0, begin, end));
    SampleSpirals spirals;
    if (orderSampler_) {
      std::vector<uint64_t> keys;
      for (int64_t i = begin; i < end; ++i) {
        keys.push_back(spiralOrderKey(options_.spiralOrder, options_.seed, order[i], schedule_.epoch));
      }
      spirals = orderSampler_->draw(keys);
    }
    const torch::Tensor loss = torch::l1_loss(network_->forward(batch, spirals), batch) *
                               batchShare(BatchShard{begin, end}, globalCount);
    const double groupLoss = loss.item<double>();
    lossValue += groupLoss;
    if (std::isfinite(groupLoss)) loss.backward();
  }
  std::vector<double> values{lossValue};
  const bool stopAgreed = parallel_.sumGradients(network_->parameters(), values, stopRequested,
                                                 "the gradients of step " + std::to_string(schedule_.globalStep + 1));
  return StepResult{values[0], stopAgreed};
}

TrainingOutcome AutoencoderTrainer::run(const std::atomic<bool>& cancel,
                                        const std::function<void(const TrainingProgress&)>& onProgress,
                                        int untilEpoch) {
  const auto trainCount = static_cast<int64_t>(dataset_.train.count);
  const int64_t stepsPerEpoch = this->stepsPerEpoch();
  const MeshSet& validation = dataset_.validation.count > 0 ? dataset_.validation : dataset_.train;
  auto lastGoodWeights = copyOfWeights();
  const auto started = std::chrono::steady_clock::now();
  const double secondsBefore = schedule_.secondsTrained;
  const int64_t stepsBefore = schedule_.globalStep;
  network_->train();

  convergence_ = assessConvergence(options_.convergence, schedule_.validationErrorPerEpoch, stepsPerEpoch);
  bool stopAgreed = false;  // distributed: some rank was asked to stop during the last step
  for (; !finished() && (untilEpoch < 0 || schedule_.epoch < untilEpoch); ++schedule_.epoch) {
    setLearningRate(schedule_.learningRate);
    const int64_t runLength = runEpochs(options_.epochs, convergence_);
    const std::vector<int64_t> order =
        epochOrder(dataset_.train.count, options_.seed, static_cast<int>(schedule_.epoch));
    const torch::Tensor orderTensor = torch::tensor(order, torch::kInt64);
    double lossSum = 0;
    int64_t lossCount = 0;
    TrainingProgress progress;
    for (; schedule_.stepInEpoch < stepsPerEpoch; ++schedule_.stepInEpoch) {
      if (stopAgreed || (!parallel_.active() && cancel.load())) return TrainingOutcome::Cancelled;
      const int64_t begin = schedule_.stepInEpoch * options_.batchSize;
      const int64_t end = std::min(trainCount, begin + options_.batchSize);
      const StepResult step = trainStep(order, orderTensor, parallel_.shard(begin, end), end - begin, cancel.load());
      const double lossValue = step.loss;
      stopAgreed = step.stopAgreed;
      if (!std::isfinite(lossValue)) {
        loadWeights(lastGoodWeights);
        std::ostringstream message;
        message << "training stopped: the loss became " << lossValue << " at epoch " << schedule_.epoch + 1
                << ", step " << schedule_.stepInEpoch + 1
                << "; the weights of the last finished epoch were kept (try a lower --lr)";
        lastError_ = message.str();
        return TrainingOutcome::NonFinite;
      }
      optimizer_->step();
      lossSum += lossValue;
      ++lossCount;
      ++schedule_.globalStep;

      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      schedule_.secondsTrained = secondsBefore + elapsed;
      progress = stepProgress(schedule_, runLength, stepsPerEpoch, options_.epochs == 0, elapsed, stepsBefore,
                              options_.batchSize);
      progress.trainLoss = lossSum / static_cast<double>(lossCount);
      if (onProgress) onProgress(progress);
    }

    const double validationError = endEpoch(validation, lossCount > 0 ? lossSum / static_cast<double>(lossCount) : 0.0,
                                            stepsPerEpoch);
    lastGoodWeights = copyOfWeights();
    if (onProgress) {
      progress.epochs = static_cast<int>(runEpochs(options_.epochs, convergence_));
      progress.stepInEpoch = stepsPerEpoch;
      progress.trainLoss = schedule_.trainLossPerEpoch.back();
      progress.validationError = validationError;
      progress.epochFinished = true;
      onProgress(progress);
    }
    schedule_.stepInEpoch = 0;
  }
  network_->eval();
  return TrainingOutcome::Finished;
}

TrainingProgress stepProgress(const TrainingState& schedule, int64_t runLength, int64_t stepsPerEpoch,
                              bool epochsEstimated, double elapsedSeconds, int64_t stepsBefore, int batchSize) {
  TrainingProgress progress;
  progress.epoch = static_cast<int>(schedule.epoch);
  progress.epochs = static_cast<int>(runLength);
  progress.epochsEstimated = epochsEstimated;
  progress.stepInEpoch = schedule.stepInEpoch + 1;
  progress.stepsPerEpoch = stepsPerEpoch;
  progress.validationError = schedule.validationErrorPerEpoch.empty() ? -1 : schedule.validationErrorPerEpoch.back();
  const double stepsDone = static_cast<double>(schedule.globalStep - stepsBefore);
  const double stepsPerSecond = elapsedSeconds > 0 ? stepsDone / elapsedSeconds : 0;
  progress.meshesPerSecond = stepsPerSecond * batchSize;
  const double stepsLeft =
      static_cast<double>((runLength - schedule.epoch) * stepsPerEpoch - schedule.stepInEpoch - 1);
  progress.etaSeconds = stepsPerSecond > 0 ? stepsLeft / stepsPerSecond : 0;
  return progress;
}

double AutoencoderTrainer::endEpoch(const MeshSet& validation, double trainLoss, int64_t stepsPerEpoch) {
  network_->eval();
  const double validationError = parallel_.fromRoot(parallel_.isRoot() ? meanError(validation) : 0.0,
                                                    "the validation of epoch " + std::to_string(schedule_.epoch + 1));
  network_->train();
  schedule_.trainLossPerEpoch.push_back(trainLoss);
  schedule_.validationErrorPerEpoch.push_back(validationError);
  if (schedule_.bestValidationError < 0 || validationError < schedule_.bestValidationError) {
    schedule_.bestValidationError = validationError;
    schedule_.bestEpoch = schedule_.epoch;
    bestWeights_ = copyOfWeights();
  }
  convergence_ = assessConvergence(options_.convergence, schedule_.validationErrorPerEpoch, stepsPerEpoch);
  if (options_.epochs > 0) {
    schedule_.learningRate *= options_.learningRateDecay;
  } else if (convergence_.reducedAtLastEpoch) {
    schedule_.learningRate *= options_.convergence.reductionFactor;
  }
  return validationError;
}

int64_t AutoencoderTrainer::stepsPerEpoch() const {
  return (static_cast<int64_t>(dataset_.train.count) + options_.batchSize - 1) / options_.batchSize;
}

bool AutoencoderTrainer::finished() const {
  return runFinished(options_.epochs, schedule_.epoch, convergence_);
}

std::string AutoencoderTrainer::stopReason() const {
  return runStopReason(options_.epochs, schedule_.epoch, convergence_);
}

TrainingState AutoencoderTrainer::trainingState() {
  torch::serialize::OutputArchive archive;
  torch::serialize::OutputArchive optimizerArchive;
  optimizer_->save(optimizerArchive);
  archive.write("optimizer", optimizerArchive);
  torch::serialize::OutputArchive current;
  for (const auto& item : network_->named_parameters()) current.write(item.key(), item.value());
  archive.write("current", current);
  torch::serialize::OutputArchive best;
  for (const auto& [name, value] : bestWeights_) best.write(name, value);
  archive.write("best", best);
  std::ostringstream stream;
  archive.save_to(stream);
  TrainingState state = schedule_;
  state.optimizerState = stream.str();
  return state;
}

void AutoencoderTrainer::resumeFrom(const TrainingState& state) {
  if (state.optimizerState.empty()) throw std::runtime_error("the checkpoint holds no optimiser state to resume from");
  std::istringstream stream(state.optimizerState);
  torch::serialize::InputArchive archive;
  archive.load_from(stream);
  torch::serialize::InputArchive optimizerArchive;
  archive.read("optimizer", optimizerArchive);
  optimizer_->load(optimizerArchive);
  torch::serialize::InputArchive current;
  archive.read("current", current);
  torch::serialize::InputArchive best;
  archive.read("best", best);
  torch::NoGradGuard noGrad;
  bestWeights_.clear();
  for (auto& item : network_->named_parameters()) {
    torch::Tensor value;
    current.read(item.key(), value);
    item.value().copy_(value);
    torch::Tensor bestValue;
    if (best.try_read(item.key(), bestValue)) bestWeights_.emplace_back(item.key(), bestValue);
  }
  schedule_ = state;
  schedule_.optimizerState.clear();
  options_.seed = state.seed;
  convergence_ = assessConvergence(options_.convergence, schedule_.validationErrorPerEpoch, stepsPerEpoch());
}

}  // namespace n3dmm
