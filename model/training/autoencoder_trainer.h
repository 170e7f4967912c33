#pragma once
// Training a spiral autoencoder the paper's way: L1 on normalised data, Adam with weight decay and a
// per-epoch learning-rate decay, seeded shuffling, best-by-validation weights. Runs on the calling
// thread; a background trainer (the explorer) calls it from its own thread with its own copy of the data.
#include <torch/torch.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "model/data/dataset.h"
#include "model/distributed/process_group.h"
#include "model/geometry/mesh_hierarchy.h"
#include "model/geometry/spiral_ordering.h"
#include "model/nn/architecture.h"
#include "model/nn/mesh_operators.h"
#include "model/nn/spiral_autoencoder.h"
#include "model/nn/spiral_order.h"
#include "model/format/checkpoint.h"
#include "model/training/convergence.h"

namespace n3dmm {

struct TrainingOptions {
  // > 0: exactly this many epochs, the learning rate times learningRateDecay after each (the paper's
  // schedule); 0: until the validation error stops improving (convergence), the rate reduced on plateaus.
  int epochs = 0;
  ConvergenceRule convergence;
  int batchSize = 16;
  double learningRate = 1e-3;
  double learningRateDecay = 0.99;  // multiplied in after every epoch of a fixed-length run
  double weightDecay = 5e-5;
  uint64_t seed = 1;
  // Training-time spiral orderings (the ablations); evaluation and the saved model use the fixed ones,
  // which are one draw of every random variant.
  SpiralOrder spiralOrder = SpiralOrder::Fixed;
};

struct TrainingProgress {
  int epoch = 0;
  int epochs = 0;                  // the run's length, or its earliest end when epochsEstimated
  bool epochsEstimated = false;    // a run until convergence: it ends at epochs at the earliest
  int64_t stepInEpoch = 0;
  int64_t stepsPerEpoch = 0;
  double trainLoss = 0;            // running mean of this epoch
  double validationError = -1;     // the last epoch's, data units
  double meshesPerSecond = 0;
  double etaSeconds = 0;
  bool epochFinished = false;      // once per epoch, after validation
  // GAN only: this step's critic loss (E[D(fake)] - E[D(real)] + the gradient penalty) and the latest
  // generator step's loss (-E[D(fake)]; 0 before the first).
  double criticLoss = 0;
  double generatorLoss = 0;
};

// The progress after the step schedule.stepInEpoch (0-based) of a run of runLength epochs, for either
// trainer: its place, the last epoch's validation, and speed and time left from the steps done since this
// call of run() began (elapsedSeconds ago, at stepsBefore). trainLoss and the GAN's losses are the caller's.
TrainingProgress stepProgress(const TrainingState& schedule, int64_t runLength, int64_t stepsPerEpoch,
                              bool epochsEstimated, double elapsedSeconds, int64_t stepsBefore, int batchSize);

enum class TrainingOutcome { Finished, Cancelled, NonFinite };

// One training step's loss over the global batch, and whether any rank of a distributed run was asked to
// stop (then every rank stops before the next step; a single process stops at once).
struct StepResult {
  double loss = 0;
  bool stopAgreed = false;
};

// The network, the data it needs and its optimiser. Construct fresh or from a checkpoint's parts.
class AutoencoderTrainer {
 public:
  // Fits the normalisation on dataset.train, builds the hierarchy and spirals of the template as the
  // architecture asks, and initialises the network from options.seed.
  AutoencoderTrainer(const Dataset& dataset, const Architecture& architecture, const TrainingOptions& options);

  // Trains data-parallel with the other ranks of group (which must outlive the trainer): every rank's
  // weights become rank 0's, each step trains on this rank's shard of the global batch and sums the
  // gradients, rank 0 validates. Throws on every rank when the ranks read different datasets.
  void distribute(ProcessGroup& group);

  // Runs epochs until finished(), cancel, or a non-finite loss (then the weights of the last finished
  // epoch are restored and lastError() says what happened). onProgress is called after every step and
  // once more after each epoch's validation. cancel is polled between steps.
  // untilEpoch >= 0 pauses after that many epochs in total (for periodic saves); progress and ETA still
  // count toward the whole run.
  TrainingOutcome run(const std::atomic<bool>& cancel, const std::function<void(const TrainingProgress&)>& onProgress,
                      int untilEpoch = -1);

  // Whether the run is over: options.epochs done, or the convergence rule says stop.
  bool finished() const;
  // Why the run ended ("converged: ...", "reached the cap of ...", "finished the 100 epochs asked for"),
  // empty while it goes on.
  std::string stopReason() const;
  // The convergence rule's reading of the validation history (also for fixed-length runs).
  const ConvergenceStatus& convergence() const { return convergence_; }

  // Mean per-vertex euclidean error (data units) of the given meshes through the network.
  double meanError(const MeshSet& meshes);
  // Reconstructions in data units (count * V * 3), batched, without gradients.
  std::vector<float> reconstruct(const MeshSet& meshes);

  // Replaces the weights with the best validation epoch's (done by the caller when training ends).
  void restoreBestWeights();
  // The best validation epoch's weights, or the current ones before the first validation.
  NamedTensors bestOrCurrentWeights() const { return bestWeights_.empty() ? copyOfWeights() : bestWeights_; }

  // The schedule with the optimiser state, current and best weights as its opaque blob, and back
  // (for --resume; the blob must come from a trainer of the same architecture and template).
  TrainingState trainingState();
  void resumeFrom(const TrainingState& state);

  SpiralAutoencoder& network() { return network_; }
  const Architecture& architecture() const { return architecture_; }
  const Normalisation& normalisation() const { return normalisation_; }
  const MeshHierarchy& hierarchy() const { return hierarchy_; }
  const std::vector<SpiralSet>& spirals() const { return spirals_; }
  const TrainingState& schedule() const { return schedule_; }
  const TrainingOptions& options() const { return options_; }
  const std::string& lastError() const { return lastError_; }

 private:
  torch::Tensor normalisedTensor(const MeshSet& meshes) const;
  // Gradients of this rank's shard of the global batch, summed over the ranks, with the global batch's
  // loss (not finite: no step must follow) and whether any rank was asked to stop.
  StepResult trainStep(const std::vector<int64_t>& order, const torch::Tensor& orderTensor, const BatchShard& shard,
                       int64_t globalCount, bool stopRequested);
  // After an epoch's steps: validates (rank 0), records the epoch, keeps the best weights, reassesses
  // convergence and sets the next epoch's learning rate. Returns the validation error.
  double endEpoch(const MeshSet& validation, double trainLoss, int64_t stepsPerEpoch);
  NamedTensors copyOfWeights() const;
  void loadWeights(const NamedTensors& weights);
  void setLearningRate(double rate);
  int64_t stepsPerEpoch() const;

  const Dataset& dataset_;
  Architecture architecture_;
  TrainingOptions options_;
  Normalisation normalisation_;
  MeshHierarchy hierarchy_;
  std::vector<SpiralSet> spirals_;
  MeshOperators operators_;
  SpiralAutoencoder network_{nullptr};
  std::unique_ptr<SpiralOrderSampler> orderSampler_;  // only for random orderings
  std::unique_ptr<torch::optim::Adam> optimizer_;
  DataParallel parallel_;         // one process unless distribute() was called
  torch::Tensor trainData_;       // [N, V, 3] normalised
  TrainingState schedule_;  // optimizerState stays empty here: trainingState() fills it
  NamedTensors bestWeights_;
  ConvergenceStatus convergence_;
  std::string lastError_;
};

}  // namespace n3dmm
