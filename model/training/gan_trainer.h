#pragma once
// The paper's mesh GAN: a Wasserstein GAN with gradient penalty (Gulrajani et al. 2017) whose generator is
// the spiral decoder and whose critic is the spiral encoder with one output (no batch norm), trained on
// the autoencoder's normalised data and hierarchy. Same machinery as AutoencoderTrainer: run() on the
// calling thread with cancel, progress, pauses for periodic saves, exact resume and a non-finite guard.
#include <torch/torch.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "model/data/dataset.h"
#include "model/geometry/mesh_hierarchy.h"
#include "model/geometry/spiral_ordering.h"
#include "model/nn/architecture.h"
#include "model/nn/mesh_operators.h"
#include "model/nn/spiral_autoencoder.h"
#include "model/training/autoencoder_trainer.h"
#include "model/format/checkpoint.h"
#include "model/training/convergence.h"
#include "model/metrics/sample_metrics.h"

namespace n3dmm {

// The GAN's convergence rule: its validation score is |1-NN accuracy - 0.5|; the learning rates stay (a
// plateau ends the run).
inline ConvergenceRule ganConvergenceRule() {
  ConvergenceRule rule;
  rule.maxReductions = 0;
  return rule;
}

struct GanOptions {
  // An epoch is one pass of the critic over the training meshes. > 0: exactly this many; 0: until the
  // validation 1-NN accuracy stops approaching 0.5 (convergence).
  int epochs = 0;
  ConvergenceRule convergence = ganConvergenceRule();
  int batchSize = 16;
  int criticSteps = 5;          // critic updates per generator update
  // Critic-only steps before the first generator step (Arjovsky et al. train the critic alone at first), so
  // that the generator's first gradients come from a critic that already tells its output from the data.
  int criticWarmupSteps = 0;
  double gradientPenalty = 10;  // lambda
  // Adam, without weight decay; the defaults are Gulrajani et al.'s (1e-4, betas 0 and 0.9).
  double learningRate = 1e-4;        // the critic's, and the generator's when generatorLearningRate is 0
  double generatorLearningRate = 0;  // > 0: the generator's own
  double beta1 = 0.0;
  double beta2 = 0.9;
  // The critic's view of a mesh. true: the normalised deformation times std / rms(std) per coordinate,
  // i.e. the deformation in data units over one global scale, so that the Wasserstein distance and the
  // penalty's unit gradient norm are in the euclidean metric of the meshes (the metric of the sample
  // metrics). false: the normalised deformation itself, where coordinates that barely move (std near the
  // floor) are blown up to rounding noise that a critic separates at once and a generator cannot match.
  bool criticInDataUnits = true;
  // After each epoch, this many generated meshes (fixed codes) are scored against as many evenly spaced
  // validation meshes (fewer when the split is smaller); the epoch with the 1-NN accuracy nearest 0.5 is
  // the best one.
  int validationSamples = 128;
  // > 0: the critic also reads Karras et al.'s minibatch standard deviation over groups of this many
  // consecutive meshes of each batch (real and generated meshes grouped apart), so that a generator that
  // draws too alike meshes is told; distributed runs give each rank whole groups. 0: off.
  int minibatchGroup = 0;
  // > 1: the critic judges packs of this many meshes, their coordinates side by side per vertex (Lin et
  // al.'s PacGAN), real and generated packed apart; a generator that draws too alike meshes makes packs of
  // look-alikes, which the data's packs are not. Batches must be whole packs; each epoch leaves out the
  // remainder of its shuffled order that would not fill one. 1: off.
  int packing = 1;
  // > 0: the generator that is validated, kept and sampled is the exponential moving average of the trained
  // one's weights (Karras et al., Yazici et al.), which smooths the adversarial game's oscillation, with
  // this decay per generator step (at most (1 + n) / (10 + n) after n steps, so that it follows the first
  // steps). Training itself is the same either way. 0: the trained weights themselves.
  double generatorAverage = 0;
  uint64_t seed = 1;
};

// The mesh structure a GAN shares with an autoencoder in one file: built from the template when absent.
struct SharedStructure {
  MeshHierarchy hierarchy;
  std::vector<SpiralSet> spirals;
  Normalisation normalisation;
};

// Meshes [B, V, C] -> packs [B / m, V, m * C]: pack p holds meshes p * m .. p * m + m - 1, mesh j's channels
// at j * C .. j * C + C - 1. Throws std::invalid_argument unless B is a multiple of m.
torch::Tensor packMeshes(const torch::Tensor& meshes, int64_t packing);

class GanTrainer {
 public:
  // Fits the normalisation on dataset.train and builds the hierarchy and spirals the architecture asks for,
  // or takes them from shared (then the architecture's level count must match the hierarchy's); the
  // networks are initialised from options.seed. Throws std::invalid_argument on bad options.
  GanTrainer(const Dataset& dataset, const Architecture& architecture, const GanOptions& options,
             const SharedStructure* shared = nullptr);

  // Trains data-parallel with the other ranks of group, as AutoencoderTrainer::distribute.
  void distribute(ProcessGroup& group);

  // Starts the generator from a trained autoencoder's decoder, with its latent Gaussian N(mean, L L^T)
  // folded into the first layer (W' = W L, b' = b + W mean), so that the prior N(0, I) reproduces the
  // autoencoder's Gaussian sampling before the first step. Throws std::runtime_error unless the decoder's
  // architecture (filters, latent size, levels) is the generator's.
  void initialiseGenerator(const AutoencoderPart& autoencoder);

  // Runs epochs until finished(), cancel, untilEpoch (>= 0: a pause after that many epochs in total)
  // or a non-finite loss (then both networks get back the weights of the last finished epoch and
  // lastError() says what happened). Progress: trainLoss is the epoch's running mean of the critic's
  // Wasserstein estimate E[D(real)] - E[D(fake)] (normalised units), validationError the last epoch's
  // validation 1-NN accuracy (lastValidation() has all three metrics).
  TrainingOutcome run(const std::atomic<bool>& cancel,
                      const std::function<void(const TrainingProgress&)>& onProgress, int untilEpoch = -1);

  // Whether the run is over (options.epochs done, or the convergence rule says stop), and why.
  bool finished() const;
  std::string stopReason() const;
  const ConvergenceStatus& convergence() const { return convergence_; }

  // What the critic sees of normalised meshes [B, V, 3] (see GanOptions::criticInDataUnits).
  torch::Tensor criticInput(const torch::Tensor& normalised) const;
  // The critic's gradient penalty lambda-free term mean_i (||grad_x D(x_i)||_2 - 1)^2 at the given critic
  // inputs [B, V, 3] (criticInput of normalised meshes; x_i a pack of them when packing), differentiable in
  // the critic's weights (create_graph).
  torch::Tensor gradientPenalty(const torch::Tensor& criticInputs);
  // The current critic's E[D(real)] - E[D(G(z))] on the first `count` training meshes and as many fixed
  // codes, without gradients: the Wasserstein estimate the critic reports.
  double wassersteinEstimate(int64_t count);
  // Sample metrics (data units) of min(options.validationSamples, meshes.count) generated meshes against
  // as many evenly spaced ones of meshes, with fixed codes so that epochs compare. Throws
  // std::invalid_argument when meshes is empty.
  SampleMetrics sampleQuality(const MeshSet& meshes);
  // The metrics of the last epoch's validation (all zero before the first).
  const SampleMetrics& lastValidation() const { return lastValidation_; }
  // Whether the critic step with this global index is followed by a generator step.
  bool isGeneratorStep(int64_t globalStep) const;
  // count meshes of the sampled generator (see sampledGenerator()) from the prior N(0, I) in data units
  // (count * V * 3), seeded, without gradients.
  std::vector<float> generate(int64_t count, uint64_t seed);

  // Generator and critic weights, prefixed as mesh_generator.h says, the generator's being the sampled
  // one's: the best validation epoch's (the current ones before the first validation), or the current ones.
  NamedTensors bestOrCurrentWeights() const { return bestWeights_.empty() ? sampledWeights() : bestWeights_; }
  NamedTensors currentWeights() const { return sampledWeights(); }
  // The trained generator's and the critic's current weights, prefixed the same way.
  NamedTensors trainedWeights() const { return copyOfWeights(); }
  // The schedule with both optimisers' state, current and best weights as its opaque blob, and back.
  TrainingState trainingState();
  void resumeFrom(const TrainingState& state);

  // The generator part of a model file: the best validation epoch's weights (or the current ones when
  // bestEpoch is false), this run's state and the prior N(0, I).
  GeneratorPart generatorPart(bool bestEpoch = true);

  // The trained generator, and the one that is validated, kept and sampled: its running average when
  // options().generatorAverage > 0, else the trained one.
  SpiralDecoder& generator() { return generator_; }
  SpiralDecoder& sampledGenerator() { return averaging() ? averagedGenerator_ : generator_; }
  SpiralEncoder& critic() { return critic_; }
  const Architecture& architecture() const { return architecture_; }
  const Normalisation& normalisation() const { return shared_.normalisation; }
  const MeshHierarchy& hierarchy() const { return shared_.hierarchy; }
  const std::vector<SpiralSet>& spirals() const { return shared_.spirals; }
  const TrainingState& schedule() const { return schedule_; }
  const GanOptions& options() const { return options_; }
  const std::string& lastError() const { return lastError_; }

 private:
  torch::Tensor normalisedTensor(const MeshSet& meshes) const;
  torch::Tensor codes(int64_t count, uint64_t stream) const;
  // The trained generator's and the critic's weights; sampledWeights() has the averaged generator's instead.
  NamedTensors copyOfWeights() const;
  NamedTensors sampledWeights() const;
  void loadWeights(const NamedTensors& weights);
  bool averaging() const { return options_.generatorAverage > 0; }
  // The averaged generator's weights, prefixed like the generator's; none without an average.
  NamedTensors averageWeights() const;
  // The average takes the generator weights of averageWeights() or sampledWeights(), or restarts at the
  // trained generator's (a new start, a broadcast, a warm start).
  void loadAverage(const NamedTensors& weights);
  void restartAverage();
  // Moves the average towards the trained generator after generator step number `update` (from 1).
  void updateAverage(int64_t update);
  // One critic step on this rank's shard (rows of the global batch of globalCount meshes) of the real
  // batch; loss and wasserstein come back as the global batch's, stopRequested (this rank's on the way in)
  // as whether any rank of a distributed run asked to stop. False: not finite (no step taken).
  bool criticStep(const torch::Tensor& real, const BatchShard& shard, int64_t globalCount, bool& stopRequested,
                  double& wasserstein, double& loss);
  bool generatorStep(double& loss);
  // The critic with options_'s minibatch group, and its optimiser.
  void buildCritic();
  // Critic scores of real and generated critic inputs (one forward, or one each when grouped or packed):
  // one per mesh, or per pack.
  torch::Tensor criticScores(const torch::Tensor& realInput, const torch::Tensor& fakeInput);
  // The critic on critic inputs [B, V, 3], packed when options_.packing > 1 (B a whole number of packs).
  torch::Tensor criticOf(const torch::Tensor& inputs);
  // Ranks get whole packs, and whole groups of packs for the minibatch statistic.
  int64_t shardGranularity() const { return int64_t{options_.packing} * std::max(1, options_.minibatchGroup); }
  // The training meshes an epoch uses: all of them, or the whole packs' worth.
  int64_t epochMeshCount() const;
  // Why a run stopped on a non-finite step: the critic's estimate, else the generator's loss.
  std::string nonFiniteLossMessage(double estimate, double generatorLoss) const;
  // After an epoch's steps: validates (rank 0), records the epoch, keeps the best weights and reassesses
  // convergence. Returns the validation 1-NN accuracy.
  double endEpoch(const MeshSet& validation, double trainLoss);
  double generatorLearningRate() const;
  int64_t stepsPerEpoch() const;
  void assessConvergence();

  const Dataset& dataset_;
  Architecture architecture_;
  GanOptions options_;
  SharedStructure shared_;
  MeshOperators operators_;
  SpiralDecoder generator_{nullptr};
  SpiralDecoder averagedGenerator_{nullptr};  // its parameters never take gradients
  SpiralEncoder critic_{nullptr};
  std::unique_ptr<torch::optim::Adam> generatorOptimizer_, criticOptimizer_;
  DataParallel parallel_;  // one process unless distribute() was called
  torch::Tensor trainData_;  // [N, V, 3] normalised
  torch::Tensor criticScale_;  // [1, V, 3], or undefined for the normalised view
  TrainingState schedule_;   // optimizerState stays empty here: trainingState() fills it
  NamedTensors bestWeights_;
  SampleMetrics lastValidation_;
  ConvergenceStatus convergence_;
  std::string lastError_;
};

}  // namespace n3dmm
