#include "model/training/background_trainer.h"

#include <ATen/Parallel.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <set>
#include <stdexcept>

#include "model/metrics/reconstruction_error.h"
#include "model/nn/cpu_parallel.h"
#include "model/training/training_runs.h"

namespace n3dmm {
namespace {

// Enough for minutes of steps between two drains; beyond that the oldest go (the UI is not looking).
constexpr size_t kMaxPendingEvents = 10000;
// Training codes behind a live snapshot's latent Gaussian (the sliders' sigma units): encoding them costs
// about as much as a few training steps.
constexpr size_t kSnapshotStatisticsMeshes = 128;
// Test meshes behind a snapshot's network and PCA errors: a few tenths of a second per snapshot.
constexpr size_t kSnapshotTestMeshes = 256;
constexpr int64_t kEncodeBatch = 64;
constexpr int kBackgroundNiceIncrement = 10;

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Linux keeps a nice value per thread and threads inherit it when created, so this covers the OpenMP
// workers this thread starts later. Raising one's own nice value needs no privilege.
void lowerThisThreadsPriority() {
  errno = 0;
  const int current = getpriority(PRIO_PROCESS, static_cast<id_t>(gettid()));
  if (errno != 0) return;  // the run then only competes harder with the UI
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), current + kBackgroundNiceIncrement);
}

// The unit of the data's coordinates, as n3dmm train finds it: the synthetic heads are in millimetres, a
// dataset folder may say so in units.txt (n3dmm synth writes it).
std::string unitsOf(const TrainingRequest& request) {
  return request.generateDefaultDataset ? "mm" : datasetFolderUnits(request.dataset.directory);
}

Dataset requestedDataset(const TrainingRequest& request) {
  Dataset dataset = request.generateDefaultDataset ? generateSyntheticDataset(request.synthetic)
                                                   : loadDataset(request.dataset);
  if (request.validationFraction > 0 && dataset.train.count >= 2) {
    splitValidation(dataset, request.validationFraction, request.seed);
  }
  return dataset;
}

// The file's metadata beyond what the exporters write.
std::vector<std::pair<std::string, std::string>> extraMetadataOf(const TrainingRequest& request) {
  std::vector<std::pair<std::string, std::string>> metadata = request.extraMetadata;
  const std::string units = unitsOf(request);
  if (!units.empty()) setMetadata(metadata, "units", units);
  return metadata;
}

NamedTensors copyOfParameters(torch::nn::Module& module) {
  NamedTensors weights;
  for (const auto& item : module.named_parameters())
    weights.emplace_back(item.key(), item.value().detach().clone());
  return weights;
}

// Mean and covariance of the network's codes of the meshes, as exportModel computes them for all of the
// training split, and their Gaussian mixture (its size by BIC: a snapshot has no validation codes).
void addCodeStatistics(AutoencoderPart& part, AutoencoderTrainer& trainer, const MeshSet& meshes,
                       size_t vertexCount) {
  torch::NoGradGuard noGrad;
  std::vector<float> normalised = meshes.positions;
  trainer.normalisation().normalise(normalised.data(), meshes.count);
  const auto count = static_cast<int64_t>(meshes.count);
  const torch::Tensor input =
      torch::from_blob(normalised.data(), {count, static_cast<int64_t>(vertexCount), 3});
  std::vector<torch::Tensor> codes;
  for (int64_t begin = 0; begin < count; begin += kEncodeBatch) {
    codes.push_back(trainer.network()->encode(input.slice(0, begin, std::min(count, begin + kEncodeBatch))));
  }
  const torch::Tensor z = torch::cat(codes).to(torch::kFloat64);
  LatentStatistics& statistics = part.latentStatistics;
  statistics.mean = z.mean(0);
  const torch::Tensor centred = z - statistics.mean;
  statistics.covariance =
      torch::matmul(centred.t(), centred) / std::max<double>(1.0, static_cast<double>(count) - 1.0);
  part.latentMixture = chooseGaussianMixture(z, torch::Tensor()).mixture;
}

// The saved schedule counts training time only: the trainers' clocks also ran while the run was paused.
void excludePausedTime(Checkpoint& checkpoint, double pausedSeconds) {
  if (checkpoint.autoencoder) {
    TrainingState& training = checkpoint.autoencoder->training;
    training.secondsTrained = std::max(0.0, training.secondsTrained - pausedSeconds);
    setMetadata(checkpoint.metadata, "training_seconds", metadataNumber(training.secondsTrained));
  }
  if (checkpoint.generator) {
    TrainingState& training = checkpoint.generator->training;
    training.secondsTrained = std::max(0.0, training.secondsTrained - pausedSeconds);
    setMetadata(checkpoint.metadata, "gan_training_seconds", metadataNumber(training.secondsTrained));
  }
}

// testMeshes: where to measure the network's and PCA's errors (none: not measured).
std::shared_ptr<const TrainingSnapshot> makeSnapshot(Checkpoint checkpoint, int64_t epoch, int64_t globalStep,
                                                     const MeshSet& testMeshes) {
  auto snapshot = std::make_shared<TrainingSnapshot>();
  snapshot->epoch = epoch;
  snapshot->globalStep = globalStep;
  if (checkpoint.autoencoder) {
    snapshot->model = std::make_shared<MorphableModel>(std::move(checkpoint));
    // Shares the model's own copy rather than keeping a second one.
    snapshot->checkpoint = std::shared_ptr<const Checkpoint>(snapshot->model, &snapshot->model->checkpoint());
    if (testMeshes.count > 0) {
      MorphableModel& model = *snapshot->model;
      const float* truth = testMeshes.positions.data();
      const size_t v = model.vertexCount();
      const std::vector<float> codes = model.encode(truth, testMeshes.count);
      snapshot->networkTestError =
          reconstructionErrors(truth, model.decode(codes.data(), testMeshes.count).data(), testMeshes.count, v).mean;
      if (snapshot->checkpoint->pca) {
        const std::vector<float> pcaCodes = model.pcaEncode(truth, testMeshes.count);
        snapshot->pcaTestError =
            reconstructionErrors(truth, model.pcaDecode(pcaCodes.data(), testMeshes.count).data(), testMeshes.count, v)
                .mean;
      }
      snapshot->testMeshesMeasured = testMeshes.count;
    }
  } else {
    snapshot->checkpoint = std::make_shared<const Checkpoint>(std::move(checkpoint));
  }
  return snapshot;
}

// What a live checkpoint of either kind of run starts from: the template, the trainer's hierarchy, spirals
// and normalisation, the PCA baseline, the sample test meshes and the dataset's name.
template <typename Trainer>
Checkpoint liveStructure(const Trainer& trainer, const Dataset& dataset, const PcaModel& pca, const MeshSet& samples) {
  Checkpoint checkpoint;
  checkpoint.templateMesh = dataset.templateMesh;
  checkpoint.hierarchy = trainer.hierarchy();
  checkpoint.spirals = trainer.spirals();
  checkpoint.normalisation = trainer.normalisation();
  checkpoint.pca = pca;
  checkpoint.sampleMeshes = samples;
  if (!samples.attributes.empty()) checkpoint.sampleAttributeNames = dataset.attributeNames;
  setMetadata(checkpoint.metadata, "dataset", dataset.description);
  return checkpoint;
}

// What the run's thread needs of either kind of run besides training and saving: the live preview.
class LiveRun {
 public:
  virtual ~LiveRun() = default;
  virtual TrainingOutcome train(const std::atomic<bool>& stop,
                                const std::function<void(const TrainingProgress&)>& onProgress,
                                const std::function<void()>& saveBetween) = 0;
  virtual const TrainingState& schedule() = 0;
  virtual std::string stopReason() = 0;
  virtual const std::string& lastError() = 0;
  // The last epoch's validation sample metrics (all zero for an autoencoder).
  virtual SampleMetrics sampleMetrics() = 0;
  // The model file: best weights, resume state, statistics of the whole training split.
  virtual Checkpoint modelFile() = 0;
  // The current weights for the live preview, cheap enough to build every epoch.
  virtual Checkpoint liveCheckpoint() = 0;
  // Where snapshots measure the network's test error (empty: they do not).
  virtual const MeshSet& snapshotTestMeshes() const = 0;
};

// The request as the options of either kind of run (AutoencoderRunOptions, GanRunOptions).
template <typename RunOptions>
RunOptions runOptionsOf(const TrainingRequest& request) {
  RunOptions options;
  options.architecture = request.architecture;
  options.training.epochs = request.epochs;
  if (request.convergence) options.training.convergence = *request.convergence;
  options.training.batchSize = request.batchSize;
  options.training.learningRate = request.learningRate;
  options.training.seed = request.seed;
  options.output = request.output;
  options.saveEveryEpochs = request.saveEveryEpochs;
  options.sampleCount = request.sampleCount;
  options.metadata = extraMetadataOf(request);
  return options;
}

// What both kinds of live run pass straight to their run (AutoencoderRun, GanRun).
template <typename Run>
class LiveRunOf : public LiveRun {
 public:
  template <typename... Arguments>
  explicit LiveRunOf(Arguments&&... arguments) : run_(std::forward<Arguments>(arguments)...) {}

  // Separate from construction so that a stop can be honoured between the two long preparations.
  void fitPca() { run_.pca(); }

  TrainingOutcome train(const std::atomic<bool>& stop, const std::function<void(const TrainingProgress&)>& onProgress,
                        const std::function<void()>& saveBetween) override {
    return run_.train(stop, onProgress, saveBetween);
  }
  const TrainingState& schedule() override { return run_.trainer().schedule(); }
  std::string stopReason() override { return run_.trainer().stopReason(); }
  const std::string& lastError() override { return run_.trainer().lastError(); }

 protected:
  Run run_;
};

class LiveAutoencoderRun final : public LiveRunOf<AutoencoderRun> {
 public:
  LiveAutoencoderRun(const TrainingRequest& request, Dataset dataset)
      : LiveRunOf(std::make_shared<const Dataset>(std::move(dataset)), runOptionsOf<AutoencoderRunOptions>(request)) {
    const Dataset& data = run_.dataset();
    const size_t v = data.vertexCount(), attributeCount = data.attributeNames.size();
    statisticsMeshes_ = evenlySpacedMeshes(data.train, kSnapshotStatisticsMeshes, v, 0);
    sampleMeshes_ = evenlySpacedMeshes(data.test, request.sampleCount, v, attributeCount);
    testMeshes_ = evenlySpacedMeshes(data.test, kSnapshotTestMeshes, v, 0);
  }

  SampleMetrics sampleMetrics() override { return {}; }
  const MeshSet& snapshotTestMeshes() const override { return testMeshes_; }
  Checkpoint modelFile() override { return run_.modelFile().first; }

  Checkpoint liveCheckpoint() override {
    AutoencoderTrainer& trainer = run_.trainer();
    Checkpoint checkpoint = liveStructure(trainer, run_.dataset(), run_.pca(), sampleMeshes_);
    AutoencoderPart part;
    part.architecture = trainer.architecture();
    part.weights = copyOfParameters(*trainer.network());
    part.training = trainer.schedule();
    addCodeStatistics(part, trainer, statisticsMeshes_, run_.dataset().vertexCount());
    checkpoint.autoencoder = std::move(part);
    for (const auto& [key, value] : run_.options().metadata) setMetadata(checkpoint.metadata, key, value);
    setMetadata(checkpoint.metadata, "epochs", std::to_string(trainer.schedule().epoch));
    return checkpoint;
  }

 private:
  MeshSet statisticsMeshes_, sampleMeshes_, testMeshes_;
};

class LiveGanRun final : public LiveRunOf<GanRun> {
 public:
  LiveGanRun(const TrainingRequest& request, Dataset dataset, std::optional<Checkpoint> beside)
      : LiveRunOf(std::make_shared<const Dataset>(std::move(dataset)), runOptionsOf<GanRunOptions>(request),
                  std::move(beside)) {
    const Dataset& data = run_.dataset();
    sampleMeshes_ = evenlySpacedMeshes(data.test, request.sampleCount, data.vertexCount(), data.attributeNames.size());
  }

  SampleMetrics sampleMetrics() override { return run_.trainer().lastValidation(); }
  const MeshSet& snapshotTestMeshes() const override { return noMeshes_; }
  Checkpoint modelFile() override { return run_.modelFile(); }

  Checkpoint liveCheckpoint() override {
    GanTrainer& trainer = run_.trainer();
    // A file's tensors are shared with it, never written.
    Checkpoint checkpoint =
        run_.base() ? *run_.base() : liveStructure(trainer, run_.dataset(), run_.pca(), sampleMeshes_);
    for (const auto& [key, value] : run_.options().metadata) setMetadata(checkpoint.metadata, key, value);
    setMetadata(checkpoint.metadata, "gan_epochs", std::to_string(trainer.schedule().epoch));
    GeneratorPart part;
    part.architecture = trainer.architecture();
    part.weights = trainer.currentWeights();
    part.training = trainer.schedule();
    const int d = part.architecture.latentSize;
    part.prior.kind = "normal";
    part.prior.mean = torch::zeros({d}, torch::kFloat32);
    part.prior.scale = torch::ones({d}, torch::kFloat32);
    checkpoint.generator = std::move(part);
    return checkpoint;
  }

 private:
  MeshSet sampleMeshes_, noMeshes_;
};

// The run's data, trainer and PCA baseline; null when stopped() says a stop came between two of the long
// preparations (it then sets the state).
std::unique_ptr<LiveRun> prepareRun(const TrainingRequest& request, const std::function<bool()>& stopped) {
  Dataset dataset = requestedDataset(request);
  if (stopped()) return nullptr;
  if (request.kind == ModelKind::Autoencoder) {
    auto autoencoder = std::make_unique<LiveAutoencoderRun>(request, std::move(dataset));
    if (stopped()) return nullptr;
    autoencoder->fitPca();
    return autoencoder;
  }
  std::optional<Checkpoint> beside;
  if (!request.besideModel.empty()) beside = besideCheckpoint(request.besideModel, dataset);
  auto gan = std::make_unique<LiveGanRun>(request, std::move(dataset), std::move(beside));
  if (stopped()) return nullptr;
  gan->fitPca();
  return gan;
}

}  // namespace

void TrainingRequest::validate() const {
  auto fail = [](const std::string& field, const std::string& problem) {
    throw std::invalid_argument("training request: " + field + ": " + problem);
  };
  if (generateDefaultDataset) {
    try {
      synthetic.validate();
    } catch (const std::invalid_argument& error) {
      fail("synthetic", error.what());
    }
  } else if (dataset.directory.empty() && dataset.trainNpy.empty()) {
    fail("dataset",
         "expected a dataset folder (or train/test .npy files and a template), or the default dataset");
  }
  if (!(validationFraction >= 0 && validationFraction <= 0.5)) {
    fail("validation fraction", "expected 0 .. 0.5, got " + std::to_string(validationFraction));
  }
  try {
    architecture.validate();
  } catch (const std::invalid_argument& error) {
    fail("architecture", error.what());
  }
  if (epochs < 0) fail("epochs", "expected >= 0 (0: until convergence), got " + std::to_string(epochs));
  if (convergence) {
    try {
      convergence->validate();
    } catch (const std::invalid_argument& error) {
      fail("convergence", error.what());
    }
  }
  if (batchSize < 1) fail("batch size", "expected >= 1, got " + std::to_string(batchSize));
  if (!(learningRate > 0) || !std::isfinite(learningRate)) {
    fail("learning rate", "expected a positive number, got " + std::to_string(learningRate));
  }
  if (threads < 0) fail("threads", "expected >= 0 (0: all cores), got " + std::to_string(threads));
  if (kind != ModelKind::Gan && !besideModel.empty()) {
    fail("beside model", "only a GAN is stored beside another model's autoencoder");
  }
  if (output.empty()) fail("output", "expected a model file path");
  const std::filesystem::path folder = output.parent_path();
  if (!folder.empty() && !std::filesystem::is_directory(folder)) {
    fail("output", "'" + output.string() + "': the folder '" + folder.string() + "' does not exist");
  }
  if (std::filesystem::is_directory(output)) fail("output", "'" + output.string() + "' is a folder");
  if (saveEveryEpochs < 0)
    fail("save every", "expected >= 0 epochs (0: only at the end), got " + std::to_string(saveEveryEpochs));
  if (snapshotEverySteps < 0) {
    fail("snapshot every", "expected >= 0 steps (0: every epoch), got " + std::to_string(snapshotEverySteps));
  }
  std::set<std::string> keys;
  for (const auto& [key, value] : extraMetadata) {
    if (key.empty()) fail("extra metadata", "empty key (value '" + value + "')");
    if (!keys.insert(key).second) fail("extra metadata", "key '" + key + "' given twice");
  }
}

double defaultLearningRate(ModelKind kind) {
  return kind == ModelKind::Gan ? 1e-4 : 1e-3;
}

const char* trainerStateName(TrainerState state) {
  switch (state) {
    case TrainerState::Idle:
      return "idle";
    case TrainerState::Preparing:
      return "preparing";
    case TrainerState::Running:
      return "running";
    case TrainerState::Paused:
      return "paused";
    case TrainerState::Saving:
      return "saving";
    case TrainerState::Finished:
      return "finished";
    case TrainerState::Failed:
      return "failed";
    case TrainerState::Stopped:
      return "stopped";
  }
  return "unknown";
}

bool isFinal(TrainerState state) {
  return state == TrainerState::Finished || state == TrainerState::Failed || state == TrainerState::Stopped;
}

BackgroundTrainer::~BackgroundTrainer() {
  stop();
  wait();
}

void BackgroundTrainer::start(const TrainingRequest& request) {
  request.validate();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (thread_.joinable() && !isFinal(pending_.state)) {
      throw std::logic_error(std::string("BackgroundTrainer::start: a run is still ") +
                             trainerStateName(pending_.state) +
                             "; stop it and wait for its final state first");
    }
  }
  wait();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopRequested_.store(false);
    pauseRequested_ = false;
    pending_ = TrainerUpdate{};
    pending_.state = TrainerState::Preparing;
  }
  thread_ = std::thread(&BackgroundTrainer::runThread, this, request);
}

void BackgroundTrainer::pause() {
  const std::lock_guard<std::mutex> lock(mutex_);
  pauseRequested_ = true;
}

void BackgroundTrainer::resume() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    pauseRequested_ = false;
  }
  pauseChanged_.notify_all();
}

void BackgroundTrainer::stop() {
  {
    // Under the mutex, so that a run about to wait for a resume cannot miss it.
    const std::lock_guard<std::mutex> lock(mutex_);
    stopRequested_.store(true);
  }
  pauseChanged_.notify_all();
}

void BackgroundTrainer::wait() {
  if (thread_.joinable()) thread_.join();
}

TrainerUpdate BackgroundTrainer::drain() {
  const std::lock_guard<std::mutex> lock(mutex_);
  TrainerUpdate update;
  update.state = pending_.state;
  update.message = pending_.message;
  update.events.swap(pending_.events);
  update.droppedEvents = std::exchange(pending_.droppedEvents, 0);
  update.snapshot = std::move(pending_.snapshot);
  pending_.snapshot.reset();
  update.saved = std::exchange(pending_.saved, false);
  update.trainerThreads = pending_.trainerThreads;
  return update;
}

void BackgroundTrainer::setState(TrainerState state, const std::string& message) {
  const std::lock_guard<std::mutex> lock(mutex_);
  pending_.state = state;
  pending_.message = message;
}

void BackgroundTrainer::publishEvent(const TrainingEvent& event) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (pending_.events.size() >= kMaxPendingEvents) {
    pending_.events.erase(pending_.events.begin());
    ++pending_.droppedEvents;
  }
  pending_.events.push_back(event);
}

void BackgroundTrainer::publishSnapshot(std::shared_ptr<const TrainingSnapshot> snapshot) {
  std::shared_ptr<const TrainingSnapshot> replaced;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    replaced = std::exchange(pending_.snapshot, std::move(snapshot));
  }
  // An undrained older snapshot is freed here, outside the lock the UI takes.
}

void BackgroundTrainer::markSaved() {
  const std::lock_guard<std::mutex> lock(mutex_);
  pending_.saved = true;
}

double BackgroundTrainer::waitWhilePaused() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!pauseRequested_ || stopRequested_.load()) return 0;
  const auto began = Clock::now();
  pending_.state = TrainerState::Paused;
  pauseChanged_.wait(lock, [this] { return !pauseRequested_ || stopRequested_.load(); });
  pending_.state = TrainerState::Running;
  return secondsSince(began);
}

void BackgroundTrainer::runThread(TrainingRequest request) {
  try {
    if (request.backgroundPriority) lowerThisThreadsPriority();
    const int threads = useThreadsOnThisThread(request.threads);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      pending_.trainerThreads = threads;
    }
    auto stoppedBeforeTraining = [this] {
      if (!stopRequested_.load()) return false;
      setState(TrainerState::Stopped, "stopped before training started; nothing was saved");
      return true;
    };

    const std::unique_ptr<LiveRun> run = prepareRun(request, stoppedBeforeTraining);
    if (!run || stoppedBeforeTraining()) return;
    setState(TrainerState::Running);

    const auto started = Clock::now();
    double pausedSeconds = 0;
    const int64_t firstStep = run->schedule().globalStep;
    auto onProgress = [&](const TrainingProgress& progress) {
      TrainingEvent event;
      event.progress = progress;
      event.globalStep = run->schedule().globalStep;
      const double trainingSeconds = secondsSince(started) - pausedSeconds;
      const double stepsPerSecond =
          trainingSeconds > 0 ? static_cast<double>(event.globalStep - firstStep) / trainingSeconds : 0;
      event.progress.meshesPerSecond = stepsPerSecond * request.batchSize;
      const double stepsLeft = static_cast<double>(
          (progress.epochs - progress.epoch) * progress.stepsPerEpoch - progress.stepInEpoch);
      event.progress.etaSeconds = stepsPerSecond > 0 ? stepsLeft / stepsPerSecond : 0;
      if (progress.epochFinished) event.sampleMetrics = run->sampleMetrics();
      publishEvent(event);
      // Not when stopping: the snapshot of the saved file follows, and a stop should not wait for this one.
      const bool snapshotDue =
          !stopRequested_.load() &&
          (request.snapshotEverySteps > 0
               ? !progress.epochFinished && event.globalStep % request.snapshotEverySteps == 0
               : progress.epochFinished);
      if (snapshotDue) {
        const int64_t epochsDone = progress.epochFinished ? progress.epoch + 1 : progress.epoch;
        publishSnapshot(
            makeSnapshot(run->liveCheckpoint(), epochsDone, event.globalStep, run->snapshotTestMeshes()));
      }
      pausedSeconds += waitWhilePaused();
    };
    auto save = [&] {
      setState(TrainerState::Saving);
      Checkpoint checkpoint = run->modelFile();
      excludePausedTime(checkpoint, pausedSeconds);
      saveCheckpoint(request.output, checkpoint);
      markSaved();
      return checkpoint;
    };

    const TrainingOutcome outcome = run->train(stopRequested_, onProgress, [&] {
      save();
      setState(TrainerState::Running);
    });

    Checkpoint saved = save();
    const TrainingState schedule = run->schedule();
    publishSnapshot(makeSnapshot(std::move(saved), schedule.epoch, schedule.globalStep, run->snapshotTestMeshes()));
    const std::string where = "saved " + request.output.string();
    if (outcome == TrainingOutcome::Finished) {
      setState(TrainerState::Finished,
               where + " after " + std::to_string(schedule.epoch) + " epochs (" + run->stopReason() + ")");
    } else if (outcome == TrainingOutcome::Cancelled) {
      setState(TrainerState::Stopped, "stopped in epoch " + std::to_string(schedule.epoch + 1) + " after " +
                                          std::to_string(schedule.stepInEpoch) + " of its steps; " + where);
    } else {
      setState(TrainerState::Failed, run->lastError() + "; " + where);
    }
  } catch (const std::exception& error) {
    setState(TrainerState::Failed, error.what());
  }
}

}  // namespace n3dmm
