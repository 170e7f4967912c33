#pragma once
// Training in the background of the explorer: one run at a time on a thread of its own, with its own data
// and networks, driven from the UI thread by start / pause / resume / stop. The UI drains progress, state
// and weight snapshots once per frame and never waits on a training step. No GL, no ImGui.
//
// Threads. Debian's LibTorch runs its CPU kernels (and ours, through at::parallel_for) on OpenMP, whose
// team size is a per-thread setting that torch initialises lazily from its process-wide default
// (torch::set_num_threads). TrainingRequest::threads sets it for the trainer thread only, so the explorer's
// decoding and torch's default keep theirs; each thread that opens parallel regions has its own team of
// workers. The default is all cores, as n3dmm train's. With backgroundPriority the trainer thread lowers its
// own scheduling priority (nice +10) before its first parallel region, so its OpenMP workers inherit it:
// the UI, its decodes and the software rasteriser get a core as soon as they want one, and the trainer has
// the cores they leave. libgomp's workers spin-wait between the many short parallel regions of a step, so a
// team whose cores are busy with other processes loses much of its speed (n3dmm train as much);
// OMP_WAIT_POLICY=PASSIVE in the process's environment avoids that (measured: docs/background-training.md).
//
// Pause, resume and stop act between training steps (the trainer calls back after every step). A paused
// run blocks in that callback, so it continues exactly where it was: same batches, same learning-rate
// schedule, same weights as an uninterrupted run. Stop is a request: stop() returns at once, the run leaves
// training after the current step (or the current epoch's validation), saves, and ends as Stopped.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "model/data/dataset.h"
#include "model/data/synthetic_dataset.h"
#include "model/nn/architecture.h"
#include "model/training/autoencoder_trainer.h"
#include "model/format/checkpoint.h"
#include "model/training/convergence.h"
#include "model/inference/morphable_model.h"
#include "model/metrics/sample_metrics.h"

namespace n3dmm {

enum class ModelKind { Autoencoder, Gan };

// What to train, as the Train panel edits it. Plain values; validate() says what is wrong.
struct TrainingRequest {
  // The data: a dataset on disk in any layout loadDataset reads, or the default synthetic heads generated
  // in memory (the dataset n3dmm synth writes, in millimetres).
  bool generateDefaultDataset = false;
  DatasetSource dataset;              // when !generateDefaultDataset
  SyntheticDatasetOptions synthetic;  // when generateDefaultDataset
  double validationFraction = 0.05;   // share of the training split held out for validation, [0, 0.5]

  ModelKind kind = ModelKind::Autoencoder;
  // Both networks of a GAN use it; the UI builds it with Architecture::fromPreset(preset, latent).
  Architecture architecture = Architecture::fromPreset("simple", 16);
  int epochs = 0;                  // > 0: exactly this many; 0: until convergence
  // The rule of a run until convergence; empty: the kind's default (ConvergenceRule(), ganConvergenceRule()).
  std::optional<ConvergenceRule> convergence;
  int batchSize = 16;
  double learningRate = 1e-3;      // Adam's initial rate; defaultLearningRate(kind) is the command line's
  uint64_t seed = 1;               // initialisation, validation split, shuffling (and the GAN's codes)
  int threads = 0;                 // OpenMP threads of the trainer thread; 0: all cores, as n3dmm train
  bool backgroundPriority = true;  // nice +10 for the trainer thread and its workers (see above)

  // GAN only (may be empty): store the generator beside this file's autoencoder, sharing its template,
  // hierarchy, spirals and normalisation (the explorer shows a generator through an autoencoder).
  std::filesystem::path besideModel;

  std::filesystem::path output;  // the .n3dmm model file, written atomically
  int saveEveryEpochs = 10;      // also save after every K epochs; 0: only at the end or on stop
  size_t sampleCount = 32;       // test meshes stored in the model file for the explorer
  int snapshotEverySteps = 0;    // a weight snapshot every N training steps; 0: after every epoch
  // Appended to the model file's metadata (e.g. n3dmm_version, which the model library does not know).
  std::vector<std::pair<std::string, std::string>> extraMetadata;

  // Throws std::invalid_argument naming the field, what it holds and what is expected (files are only
  // checked for existence when the run loads them; the output's folder must exist).
  void validate() const;
};

// The command line's default initial learning rate for the kind (1e-3 autoencoder, 1e-4 GAN).
double defaultLearningRate(ModelKind kind);

enum class TrainerState { Idle, Preparing, Running, Paused, Saving, Finished, Failed, Stopped };
const char* trainerStateName(TrainerState state);
// Finished, Failed or Stopped: the run's thread has nothing left to do.
bool isFinal(TrainerState state);

// One callback of the trainer: after a step, or once more after an epoch's validation (epochFinished).
struct TrainingEvent {
  // The trainer's progress, except meshesPerSecond and etaSeconds, which count training time only (since
  // the run started, pauses excluded). trainLoss: the autoencoder's running L1 loss of the epoch
  // (normalised units); the GAN's running mean of the critic's Wasserstein estimate E[D(real)] - E[D(G(z))],
  // with the step's critic and generator losses in progress.criticLoss and generatorLoss. validationError: the last
  // epoch's mean per-vertex error (data units), or the GAN's validation 1-NN accuracy; -1 before the first.
  TrainingProgress progress;
  int64_t globalStep = 0;  // training steps done, from the start of the run
  // GAN, when progress.epochFinished: all three sample metrics of the epoch's validation.
  SampleMetrics sampleMetrics;
};

// A copy of the weights being trained, built on the trainer thread and never touched by it once published.
// The checkpoint holds the current (not the best) weights, the schedule without optimiser state, latent
// statistics of up to 128 evenly spaced training meshes' codes, the PCA baseline and the test meshes. The
// last snapshot of a run that saved is the model file's content itself (best weights, full statistics).
struct TrainingSnapshot {
  int64_t epoch = 0;       // epochs finished
  int64_t globalStep = 0;  // training steps done
  std::shared_ptr<const Checkpoint> checkpoint;
  // Ready to decode, when the checkpoint holds an autoencoder (an autoencoder run, or a GAN beside one);
  // its checkpoint() is *checkpoint. The UI may use it from any one thread at a time.
  std::shared_ptr<MorphableModel> model;
  // An autoencoder run's mean per-vertex error (data units) of these weights and of its PCA baseline on
  // up to 256 evenly spaced test meshes (-1: not measured, as for a GAN run).
  double networkTestError = -1;
  double pcaTestError = -1;
  size_t testMeshesMeasured = 0;
};

// What happened since the last drain.
struct TrainerUpdate {
  TrainerState state = TrainerState::Idle;
  std::string message;                // Failed: what went wrong; Finished and Stopped: what was saved where
  std::vector<TrainingEvent> events;  // oldest first
  size_t droppedEvents = 0;  // events discarded because more than 10000 waited (the UI did not drain)
  std::shared_ptr<const TrainingSnapshot> snapshot;  // the latest new one, else null
  bool saved = false;                                // request.output was written
  int trainerThreads = 0;  // OpenMP threads of the trainer thread, once it is preparing
};

// Its methods are for one thread, the UI's; the run's own thread only publishes, under a mutex.
class BackgroundTrainer {
 public:
  BackgroundTrainer() = default;
  // Stops a run in progress (which saves it) and waits for its thread.
  ~BackgroundTrainer();
  BackgroundTrainer(const BackgroundTrainer&) = delete;
  BackgroundTrainer& operator=(const BackgroundTrainer&) = delete;

  // Validates the request (throws std::invalid_argument, nothing starts) and starts a run on a new thread.
  // Everything later (a missing dataset, a failed save) ends the run as Failed with the message. Throws
  // std::logic_error while a previous run has not reached a final state. Pending updates are discarded.
  void start(const TrainingRequest& request);
  // Requests a pause after the current step; the state becomes Paused when the run waits.
  void pause();
  void resume();
  // Requests the run to stop (also when paused); returns at once. The run saves and ends as Stopped;
  // before its first training step it ends as Stopped without saving.
  void stop();
  // Blocks until the run's thread has ended (at once when there is none).
  void wait();

  // Everything published since the last call; cheap, never waits for a training step.
  TrainerUpdate drain();

 private:
  void runThread(TrainingRequest request);
  void setState(TrainerState state, const std::string& message = "");
  void publishEvent(const TrainingEvent& event);
  void publishSnapshot(std::shared_ptr<const TrainingSnapshot> snapshot);
  void markSaved();
  // Blocks while a pause is requested (and no stop); returns the seconds spent paused.
  double waitWhilePaused();

  std::thread thread_;
  std::atomic<bool> stopRequested_{false};

  mutable std::mutex mutex_;  // guards everything below
  std::condition_variable pauseChanged_;
  bool pauseRequested_ = false;
  TrainerUpdate pending_;
};

}  // namespace n3dmm
