// GCC 12 reports a false -Wstringop-overflow inside std::vector<float> copies here (GCC bug 106199).
#pragma GCC diagnostic ignored "-Wstringop-overflow"

#include "model/training/background_trainer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "model/core/atomic_file.h"
#include "model/core/random.h"
#include "model/inference/mesh_generator.h"
#include "model/training/model_export.h"
#include "tests/model/training/training_fixtures.h"

namespace n3dmm {
namespace {

using testing::smallDataset;
using testing::tinyArchitecture;

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A scratch folder per test, removed afterwards; the dataset goes there in the Neural3DMM layout, as the
// Train panel would find it on disk.
class BackgroundTrainerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // This thread's own torch work (loading, decoding) on one thread, as the trainer's in these tests.
    threads_ = torch::get_num_threads();
    torch::set_num_threads(1);
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    folder_ = fs::temp_directory_path() / ("n3dmm-background-" + std::to_string(::getpid()) + "-" + name);
    fs::remove_all(folder_);
    fs::create_directories(folder_ / "data");
    const Dataset dataset = smallDataset(34, 4, 11);
    writeNeural3dmmDataset(folder_ / "data", dataset.templateMesh, {}, dataset.train, dataset.test);
    std::ofstream(folder_ / "data" / "units.txt") << "mm\n";
  }
  void TearDown() override {
    fs::remove_all(folder_);
    torch::set_num_threads(threads_);
  }

  // One thread, so that runs are bit-for-bit repeatable; 32 training meshes at batch 16: 2 steps an epoch.
  TrainingRequest request(const std::string& output, int epochs) const {
    TrainingRequest request;
    request.dataset.directory = folder_ / "data";
    request.validationFraction = 0.05;
    request.architecture = tinyArchitecture();
    request.epochs = epochs;
    request.batchSize = 16;
    request.threads = 1;
    request.output = folder_ / output;
    request.saveEveryEpochs = 0;
    request.sampleCount = 3;
    request.extraMetadata = {{"trained_by", "background trainer test"}};
    return request;
  }

  fs::path folder_;
  int threads_ = 1;
};

// Drains like a UI frame loop until the state is final (or the deadline passes), collecting everything.
struct Drained {
  TrainerState state = TrainerState::Idle;
  std::string message;
  std::vector<TrainingEvent> events;
  std::vector<std::shared_ptr<const TrainingSnapshot>> snapshots;
  bool saved = false;
  int trainerThreads = 0;

  void take(TrainerUpdate update) {
    state = update.state;
    message = update.message;
    events.insert(events.end(), update.events.begin(), update.events.end());
    if (update.snapshot) snapshots.push_back(update.snapshot);
    saved = saved || update.saved;
    trainerThreads = update.trainerThreads;
  }
};

template <typename Condition>
bool drainUntil(BackgroundTrainer& trainer, Drained& drained, Condition condition, double seconds = 60) {
  const auto start = Clock::now();
  while (secondsSince(start) < seconds) {
    drained.take(trainer.drain());
    if (condition(drained)) return true;
    std::this_thread::sleep_for(2ms);
  }
  return false;
}

Drained drainToTheEnd(BackgroundTrainer& trainer) {
  Drained drained;
  EXPECT_TRUE(drainUntil(
      trainer, drained, [](const Drained& d) { return isFinal(d.state); }, 120))
      << "still " << trainerStateName(drained.state);
  trainer.wait();
  drained.take(trainer.drain());
  return drained;
}

void expectSameParameters(const NamedTensors& a, const NamedTensors& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].first, b[i].first);
    EXPECT_TRUE(torch::equal(a[i].second, b[i].second)) << a[i].first;
  }
}

TEST_F(BackgroundTrainerTest, ShortRunFinishesAndWritesALoadableCheckpoint) {
  TrainingRequest plain = request("short.n3dmm", 3);
  plain.saveEveryEpochs = 2;
  BackgroundTrainer trainer;
  trainer.start(plain);
  const Drained drained = drainToTheEnd(trainer);

  ASSERT_EQ(drained.state, TrainerState::Finished) << drained.message;
  EXPECT_NE(drained.message.find("short.n3dmm"), std::string::npos) << drained.message;
  EXPECT_TRUE(drained.saved);
  EXPECT_EQ(drained.trainerThreads, 1);
  std::vector<int> finishedEpochs;
  for (const TrainingEvent& event : drained.events) {
    if (event.progress.epochFinished) finishedEpochs.push_back(event.progress.epoch);
    EXPECT_GT(event.progress.meshesPerSecond, 0);
    EXPECT_GE(event.progress.etaSeconds, 0);
    EXPECT_TRUE(std::isfinite(event.progress.trainLoss));
  }
  EXPECT_EQ(finishedEpochs, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(drained.events.back().globalStep, 3 * 2);
  EXPECT_DOUBLE_EQ(drained.events.back().progress.etaSeconds, 0);
  EXPECT_GT(drained.events.back().progress.validationError, 0);

  MorphableModel model = MorphableModel::load(plain.output);
  const Checkpoint& file = model.checkpoint();
  EXPECT_EQ(file.autoencoder->training.epoch, 3);
  EXPECT_FALSE(file.autoencoder->training.optimizerState.empty());
  EXPECT_EQ(file.sampleMeshes.count, 3u);
  auto metadata = [&](const std::string& key) {
    for (const auto& [name, value] : file.metadata) {
      if (name == key) return value;
    }
    return std::string("(missing)");
  };
  EXPECT_EQ(metadata("units"), "mm");
  EXPECT_EQ(metadata("trained_by"), "background trainer test");
  EXPECT_EQ(metadata("epochs"), "3");
  const std::vector<float> decoded = model.decode(model.checkpoint()
                                                      .autoencoder->latentStatistics.mean.to(torch::kFloat32)
                                                      .contiguous()
                                                      .data_ptr<float>(),
                                                  1);
  ASSERT_EQ(decoded.size(), model.vertexCount() * 3);
  for (float value : decoded) ASSERT_TRUE(std::isfinite(value));

  // The last snapshot is the file's content: what the viewer follows is what was saved.
  ASSERT_FALSE(drained.snapshots.empty());
  const TrainingSnapshot& last = *drained.snapshots.back();
  EXPECT_EQ(last.epoch, 3);
  ASSERT_TRUE(last.model);
  EXPECT_EQ(last.checkpoint.get(), &last.model->checkpoint());
  expectSameParameters(last.checkpoint->autoencoder->weights, file.autoencoder->weights);
}

TEST_F(BackgroundTrainerTest, RunUntilConvergenceEndsWithItsReasonInTheMessageAndTheFile) {
  TrainingRequest untilConvergence = request("auto.n3dmm", 0);
  ConvergenceRule rule;
  rule.minSteps = 6;
  rule.maxSteps = 60;  // 30 epochs of 2 steps
  rule.patienceEpochs = 2;
  rule.patienceSteps = 0;
  rule.smoothingSteps = 0;
  rule.minImprovement = 0.5;
  rule.maxReductions = 1;
  untilConvergence.convergence = rule;
  BackgroundTrainer trainer;
  trainer.start(untilConvergence);
  const Drained drained = drainToTheEnd(trainer);
  ASSERT_EQ(drained.state, TrainerState::Finished) << drained.message;
  const MorphableModel model = MorphableModel::load(untilConvergence.output);
  const int64_t epochs = model.checkpoint().autoencoder->training.epoch;
  EXPECT_GE(model.checkpoint().autoencoder->training.globalStep, 6);
  EXPECT_LE(epochs, 30);
  std::string reason;
  for (const auto& [name, value] : model.checkpoint().metadata) {
    if (name == "stop_reason") reason = value;
  }
  EXPECT_TRUE(reason.rfind("converged: ", 0) == 0 || reason == "reached the cap of 60 steps") << reason;
  EXPECT_NE(drained.message.find("after " + std::to_string(epochs) + " epochs (" + reason + ")"), std::string::npos)
      << drained.message;
  // The progress said the run would end no earlier than it did.
  for (const TrainingEvent& event : drained.events) {
    EXPECT_TRUE(event.progress.epochsEstimated);
    EXPECT_LE(event.progress.epochs, epochs);
  }

  TrainingRequest badRule = request("never.n3dmm", 0);
  rule.maxSteps = 2;
  badRule.convergence = rule;
  EXPECT_THROW(trainer.start(badRule), std::invalid_argument);
}

TEST_F(BackgroundTrainerTest, PausedAndResumedRunGivesTheWeightsOfAnUninterruptedOne) {
  TrainingRequest plain = request("straight.n3dmm", 4);
  plain.saveEveryEpochs = 3;
  {
    BackgroundTrainer straight;
    straight.start(plain);
    ASSERT_EQ(drainToTheEnd(straight).state, TrainerState::Finished);
  }

  TrainingRequest paused = plain;
  paused.output = folder_ / "paused.n3dmm";
  BackgroundTrainer trainer;
  const auto started = Clock::now();
  trainer.start(paused);
  trainer.pause();  // the run waits after its current step: the first, as it is still preparing
  Drained drained;
  double pausedSeconds = 0;
  // Twice: after the first step, and again mid-run (wherever the run is when the request comes).
  for (int round = 0; round < 2; ++round) {
    ASSERT_TRUE(
        drainUntil(trainer, drained, [](const Drained& d) { return d.state == TrainerState::Paused; }))
        << trainerStateName(drained.state) << ": " << drained.message;
    const int64_t stepWhenPaused = drained.events.back().globalStep;
    const auto pauseStarted = Clock::now();
    std::this_thread::sleep_for(300ms);
    drained.take(trainer.drain());
    EXPECT_EQ(drained.state, TrainerState::Paused);
    EXPECT_EQ(drained.events.back().globalStep, stepWhenPaused) << "a paused run took a step";
    trainer.resume();
    pausedSeconds += secondsSince(pauseStarted);
    if (round == 0) {
      ASSERT_TRUE(drainUntil(trainer, drained, [&](const Drained& d) {
        return d.events.back().globalStep >= stepWhenPaused + 2;
      }));
      trainer.pause();
    }
  }
  const Drained rest = drainToTheEnd(trainer);
  const double wallSeconds = secondsSince(started);
  ASSERT_EQ(rest.state, TrainerState::Finished) << rest.message;

  const Checkpoint a = loadCheckpoint(plain.output);
  const Checkpoint b = loadCheckpoint(paused.output);
  expectSameParameters(a.autoencoder->weights, b.autoencoder->weights);
  const TrainingState& sa = a.autoencoder->training;
  const TrainingState& sb = b.autoencoder->training;
  EXPECT_EQ(sa.trainLossPerEpoch, sb.trainLossPerEpoch);
  EXPECT_EQ(sa.validationErrorPerEpoch, sb.validationErrorPerEpoch);
  EXPECT_EQ(sa.globalStep, sb.globalStep);
  EXPECT_DOUBLE_EQ(sa.learningRate, sb.learningRate);
  // The resume states (current weights, Adam's moments) agree too: one more epoch from each gives the same
  // weights. (Their bytes differ: Adam's state is keyed by parameter addresses.)
  auto oneMoreEpoch = [&](const Checkpoint& file) {
    Dataset dataset = loadDataset(plain.dataset);
    splitValidation(dataset, plain.validationFraction, plain.seed);
    TrainingOptions options;
    options.epochs = plain.epochs + 1;
    options.batchSize = plain.batchSize;
    options.learningRate = plain.learningRate;
    options.seed = plain.seed;
    AutoencoderTrainer resumed(dataset, plain.architecture, options);
    resumed.resumeFrom(file.autoencoder->training);
    const std::atomic<bool> cancel{false};
    EXPECT_EQ(resumed.run(cancel, nullptr), TrainingOutcome::Finished);
    NamedTensors weights;
    for (const auto& item : resumed.network()->named_parameters())
      weights.emplace_back(item.key(), item.value().clone());
    return weights;
  };
  expectSameParameters(oneMoreEpoch(a), oneMoreEpoch(b));
  // Time spent paused is not training time.
  EXPECT_LE(sb.secondsTrained, wallSeconds - 0.8 * pausedSeconds);
}

// Holds every atomic write of one file at its first stage until the test releases it, through the
// writer's own stage reports: a test can then see what a caller did while that save was under way. The
// guard lets the write go after a minute, so that a caller that waited for it fails instead of hanging.
class HeldSave {
 public:
  explicit HeldSave(std::string fileName) {
    std::lock_guard<std::mutex> lock(mutex_);
    fileName_ = std::move(fileName);
    reached_ = released_ = timedOut_ = false;
    setAtomicWriteObserver(&HeldSave::observe);
  }
  ~HeldSave() {
    release();
    setAtomicWriteObserver(nullptr);
  }
  HeldSave(const HeldSave&) = delete;
  HeldSave& operator=(const HeldSave&) = delete;

  bool waitUntilReached() {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, std::chrono::seconds(120), [] { return reached_; });
  }
  void release() {
    std::lock_guard<std::mutex> lock(mutex_);
    released_ = true;
    changed_.notify_all();
  }
  bool timedOut() {
    std::lock_guard<std::mutex> lock(mutex_);
    return timedOut_;
  }

 private:
  static void observe(const fs::path& path, AtomicWriteStage stage) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (stage != AtomicWriteStage::TemporaryCreated || path.filename() != fileName_) return;
    reached_ = true;
    changed_.notify_all();
    if (!changed_.wait_for(lock, std::chrono::seconds(60), [] { return released_; })) timedOut_ = true;
  }
  static inline std::mutex mutex_;
  static inline std::condition_variable changed_;
  static inline std::string fileName_;
  static inline bool reached_ = false, released_ = false, timedOut_ = false;
};

TEST_F(BackgroundTrainerTest, StopReturnsAtOnceAndTheRunEndsAfterItsStepAndSavesAResumableFile) {
  HeldSave held("stopped.n3dmm");
  BackgroundTrainer trainer;
  trainer.start(request("stopped.n3dmm", 100000));
  Drained drained;
  ASSERT_TRUE(drainUntil(trainer, drained, [](const Drained& d) { return d.events.size() >= 5; }))
      << trainerStateName(drained.state) << ": " << drained.message;
  trainer.stop();
  // stop() only asks: it has returned although the save it leads to is held until released below (a stop()
  // that waited for the save would have returned only when the guard let the save go).
  ASSERT_TRUE(held.waitUntilReached()) << "the stopped run never started its save";
  drained.take(trainer.drain());
  EXPECT_FALSE(isFinal(drained.state)) << "the run ended before its save: " << trainerStateName(drained.state);
  held.release();
  trainer.wait();
  EXPECT_FALSE(held.timedOut()) << "stop() waited for the save";
  drained.take(trainer.drain());
  ASSERT_EQ(drained.state, TrainerState::Stopped) << drained.message;
  EXPECT_TRUE(drained.saved);
  EXPECT_NE(drained.message.find("stopped.n3dmm"), std::string::npos) << drained.message;

  // The run ended at a step boundary, long before its 100,000 epochs, and the file resumes from that step.
  const Checkpoint file = loadCheckpoint(folder_ / "stopped.n3dmm");
  const TrainingState& training = file.autoencoder->training;
  EXPECT_EQ(training.globalStep, drained.events.back().globalStep);
  EXPECT_EQ(training.epoch * 2 + training.stepInEpoch, training.globalStep);
  EXPECT_LT(training.epoch, 100000);
  EXPECT_FALSE(training.optimizerState.empty());
}

TEST_F(BackgroundTrainerTest, StopWhilePausedSavesAndEnds) {
  BackgroundTrainer trainer;
  trainer.start(request("paused-stop.n3dmm", 100000));
  trainer.pause();
  Drained drained;
  ASSERT_TRUE(drainUntil(trainer, drained, [](const Drained& d) { return d.state == TrainerState::Paused; }));
  trainer.stop();
  ASSERT_TRUE(drainUntil(trainer, drained, [](const Drained& d) { return d.state != TrainerState::Paused; }));
  trainer.wait();
  drained.take(trainer.drain());
  EXPECT_EQ(drained.state, TrainerState::Stopped) << drained.message;
  EXPECT_EQ(loadCheckpoint(folder_ / "paused-stop.n3dmm").autoencoder->training.globalStep,
            drained.events.back().globalStep);
}

TEST_F(BackgroundTrainerTest, SnapshotsReachTheViewerAsIndependentCopies) {
  TrainingRequest plain = request("snapshots.n3dmm", 3);
  plain.snapshotEverySteps = 2;  // an epoch is 2 steps: one live snapshot per epoch, then the file's
  BackgroundTrainer trainer;
  trainer.start(plain);
  Drained drained;
  ASSERT_TRUE(drainUntil(trainer, drained, [](const Drained& d) { return !d.snapshots.empty(); }));
  const std::shared_ptr<const TrainingSnapshot> first = drained.snapshots.front();
  NamedTensors firstWeights;
  for (const auto& [name, value] : first->checkpoint->autoencoder->weights)
    firstWeights.emplace_back(name, value.clone());
  const Drained rest = drainToTheEnd(trainer);
  drained.snapshots.insert(drained.snapshots.end(), rest.snapshots.begin(), rest.snapshots.end());
  ASSERT_EQ(rest.state, TrainerState::Finished) << rest.message;

  // Snapshots may be skipped when two arrive between drains, never reordered; the last, the file's, may
  // come at the step of the last live one.
  ASSERT_GE(drained.snapshots.size(), 2u);
  for (size_t i = 1; i < drained.snapshots.size(); ++i) {
    const bool last = i + 1 == drained.snapshots.size();
    EXPECT_GE(drained.snapshots[i]->globalStep, drained.snapshots[i - 1]->globalStep + (last ? 0 : 1));
  }
  EXPECT_EQ(first->globalStep % 2, 0);
  // A snapshot is the weights of its moment: training on does not reach into it.
  expectSameParameters(first->checkpoint->autoencoder->weights, firstWeights);
  const Checkpoint file = loadCheckpoint(plain.output);
  bool differs = false;
  for (size_t i = 0; i < firstWeights.size(); ++i) {
    differs = differs || !torch::equal(firstWeights[i].second, file.autoencoder->weights[i].second);
  }
  EXPECT_TRUE(differs) << "the snapshot after step 2 already holds the final weights";

  // A live snapshot is a complete model: it passes the file checks, and decodes.
  EXPECT_NO_THROW(validateCheckpoint(*first->checkpoint, "snapshot"));
  ASSERT_TRUE(first->model);
  EXPECT_EQ(first->checkpoint->sampleMeshes.count, 3u);
  const Checkpoint& live = *first->checkpoint;
  EXPECT_EQ(live.autoencoder->latentStatistics.covariance.size(0), 8);
  const std::vector<float> code(8, 0.5f);
  const std::vector<float> decoded = first->model->decode(code.data(), 1);
  ASSERT_EQ(decoded.size(), first->model->vertexCount() * 3);
  for (float value : decoded) ASSERT_TRUE(std::isfinite(value));

  // Each snapshot measures its weights and the PCA baseline on the test split (4 meshes here); the last
  // one's figures are those of the file's weights.
  const TrainingSnapshot& last = *drained.snapshots.back();
  EXPECT_EQ(first->testMeshesMeasured, 4u);
  EXPECT_GT(first->networkTestError, 0);
  EXPECT_GT(first->pcaTestError, 0);
  const ModelEvaluation evaluation = evaluateModel(file, loadDataset(plain.dataset).test);
  EXPECT_NEAR(last.networkTestError, evaluation.network.mean, 1e-4 * evaluation.network.mean);
  EXPECT_NEAR(last.pcaTestError, evaluation.pca.mean, 1e-4 * evaluation.pca.mean);
}

TEST_F(BackgroundTrainerTest, FailuresArriveAsAFailedStateWithTheMessage) {
  TrainingRequest missing = request("missing.n3dmm", 2);
  missing.dataset.directory = folder_ / "no-such-data";
  BackgroundTrainer trainer;
  ASSERT_NO_THROW(trainer.start(missing));
  const Drained drained = drainToTheEnd(trainer);
  EXPECT_EQ(drained.state, TrainerState::Failed);
  EXPECT_NE(drained.message.find("no-such-data"), std::string::npos) << drained.message;
  EXPECT_FALSE(fs::exists(missing.output));

  // A request that cannot work is refused before anything starts, naming the field.
  TrainingRequest noEpochs = request("never.n3dmm", -1);
  try {
    trainer.start(noEpochs);
    FAIL() << "a request for -1 epochs started";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("epochs"), std::string::npos) << error.what();
  }
  TrainingRequest nowhere = request("never.n3dmm", 1);
  nowhere.output = folder_ / "no-such-folder" / "model.n3dmm";
  EXPECT_THROW(trainer.start(nowhere), std::invalid_argument);
  EXPECT_EQ(trainer.drain().state, TrainerState::Failed)
      << "the refused requests replaced the last run's state";
}

// Every field of a request is checked before anything starts, the message naming the field and what it
// expected (docs/bad-input.md, training requests).
TEST_F(BackgroundTrainerTest, EveryBadRequestFieldIsRefusedNamingTheFieldBeforeAnythingStarts) {
  auto refusal = [](const TrainingRequest& bad) -> std::string {
    try {
      bad.validate();
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
    return "(accepted)";
  };
  const TrainingRequest good = request("never.n3dmm", 1);
  EXPECT_EQ(refusal(good), "(accepted)");
  auto with = [&](const std::function<void(TrainingRequest&)>& change) {
    TrainingRequest bad = good;
    change(bad);
    return refusal(bad);
  };
  EXPECT_EQ(with([](TrainingRequest& r) { r.validationFraction = 0.6; }),
            "training request: validation fraction: expected 0 .. 0.5, got 0.600000");
  EXPECT_EQ(with([](TrainingRequest& r) { r.batchSize = 0; }), "training request: batch size: expected >= 1, got 0");
  EXPECT_EQ(with([](TrainingRequest& r) { r.learningRate = 0; }),
            "training request: learning rate: expected a positive number, got 0.000000");
  EXPECT_EQ(with([](TrainingRequest& r) { r.learningRate = std::nan(""); }),
            "training request: learning rate: expected a positive number, got nan");
  EXPECT_EQ(with([](TrainingRequest& r) { r.threads = -1; }),
            "training request: threads: expected >= 0 (0: all cores), got -1");
  EXPECT_EQ(with([](TrainingRequest& r) { r.saveEveryEpochs = -2; }),
            "training request: save every: expected >= 0 epochs (0: only at the end), got -2");
  EXPECT_EQ(with([](TrainingRequest& r) { r.snapshotEverySteps = -3; }),
            "training request: snapshot every: expected >= 0 steps (0: every epoch), got -3");
  EXPECT_EQ(with([](TrainingRequest& r) { r.extraMetadata = {{"", "v"}}; }),
            "training request: extra metadata: empty key (value 'v')");
  EXPECT_EQ(with([](TrainingRequest& r) { r.extraMetadata = {{"k", "1"}, {"k", "2"}}; }),
            "training request: extra metadata: key 'k' given twice");
  EXPECT_EQ(with([&](TrainingRequest& r) { r.output = folder_ / "data"; }),
            "training request: output: '" + (folder_ / "data").string() + "' is a folder");
  BackgroundTrainer trainer;
  TrainingRequest folderOutput = good;
  folderOutput.output = folder_ / "data";
  EXPECT_THROW(trainer.start(folderOutput), std::invalid_argument);
  EXPECT_EQ(trainer.drain().state, TrainerState::Idle) << "a refused request started a run";
}

// A run whose loss becomes non-finite ends Failed, says so and where it saved the last good weights. A
// learning rate of 1e30 makes Adam's first step (about lr in size) overflow the next forward pass.
TEST_F(BackgroundTrainerTest, ANonFiniteLossEndsTheRunFailedWithTheMessageAndWhereTheGoodWeightsWereSaved) {
  TrainingRequest explosive = request("diverged.n3dmm", 3);
  explosive.learningRate = 1e30;
  BackgroundTrainer trainer;
  trainer.start(explosive);
  const Drained drained = drainToTheEnd(trainer);
  ASSERT_EQ(drained.state, TrainerState::Failed) << drained.message;
  EXPECT_EQ(drained.message.rfind("training stopped: the loss became ", 0), 0u) << drained.message;
  const std::string saved = "; the weights of the last finished epoch were kept (try a lower --lr); saved " +
                            explosive.output.string();
  ASSERT_GE(drained.message.size(), saved.size());
  EXPECT_EQ(drained.message.substr(drained.message.size() - saved.size()), saved) << drained.message;
  const Checkpoint file = loadCheckpoint(explosive.output);
  for (const auto& [name, tensor] : file.autoencoder->weights) {
    EXPECT_TRUE(torch::isfinite(tensor).all().item<bool>()) << name;
  }
}

TEST_F(BackgroundTrainerTest, DestroyingARunningTrainerStopsSavesAndJoins) {
  {
    BackgroundTrainer trainer;
    trainer.start(request("destroyed.n3dmm", 100000));
    Drained drained;
    ASSERT_TRUE(drainUntil(trainer, drained, [](const Drained& d) { return !d.events.empty(); }));
    // A second start while running is a programming error, and leaves the run alone.
    EXPECT_THROW(trainer.start(request("second.n3dmm", 1)), std::logic_error);
  }
  const Checkpoint file = loadCheckpoint(folder_ / "destroyed.n3dmm");
  EXPECT_GE(file.autoencoder->training.globalStep, 1);
  EXPECT_FALSE(fs::exists(folder_ / "second.n3dmm"));
}

TEST_F(BackgroundTrainerTest, ThreadCountAppliesToTheTrainerThreadOnly) {
  torch::set_num_threads(2);
  BackgroundTrainer trainer;
  trainer.start(request("threads.n3dmm", 1));
  const Drained drained = drainToTheEnd(trainer);
  EXPECT_EQ(drained.trainerThreads, 1);
  // Threads that start torch later take its process-wide default: still this thread's 2.
  int laterThread = 0;
  std::thread([&] { laterThread = torch::get_num_threads(); }).join();
  EXPECT_EQ(laterThread, 2) << "the trainer changed torch's default";
  EXPECT_EQ(torch::get_num_threads(), 2) << "the trainer changed this thread's count";
  torch::set_num_threads(1);
  EXPECT_EQ(drained.state, TrainerState::Finished) << drained.message;
}

TEST_F(BackgroundTrainerTest, GanRunReportsItsEstimateAndSampleMetricsAndJoinsAnAutoencoder) {
  const TrainingRequest autoencoder = request("autoencoder.n3dmm", 1);
  {
    BackgroundTrainer trainer;
    trainer.start(autoencoder);
    ASSERT_EQ(drainToTheEnd(trainer).state, TrainerState::Finished);
  }
  TrainingRequest gan = request("gan.n3dmm", 3);  // 6 steps: the fifth is the first generator step
  gan.kind = ModelKind::Gan;
  gan.learningRate = defaultLearningRate(ModelKind::Gan);
  gan.besideModel = autoencoder.output;
  BackgroundTrainer trainer;
  trainer.start(gan);
  const Drained drained = drainToTheEnd(trainer);
  ASSERT_EQ(drained.state, TrainerState::Finished) << drained.message;
  int epochs = 0, withGeneratorLoss = 0;
  for (const TrainingEvent& event : drained.events) {
    EXPECT_TRUE(std::isfinite(event.progress.trainLoss));
    if (!event.progress.epochFinished) {
      // The critic's loss includes the (positive) penalty, so it is never minus the estimate exactly.
      EXPECT_TRUE(std::isfinite(event.progress.criticLoss));
      EXPECT_NE(event.progress.criticLoss, 0);
      if (event.progress.generatorLoss != 0) ++withGeneratorLoss;
      continue;
    }
    ++epochs;
    EXPECT_DOUBLE_EQ(event.sampleMetrics.nearestNeighbourAccuracy, event.progress.validationError);
    EXPECT_GT(event.sampleMetrics.minimumMatchingDistance, 0);
    EXPECT_GT(event.sampleMetrics.coverage, 0);
  }
  EXPECT_EQ(epochs, 3);
  EXPECT_GT(withGeneratorLoss, 0) << "no step reported a generator loss";

  // Beside an autoencoder, the snapshots are models the explorer shows, with the generator in them.
  ASSERT_GE(drained.snapshots.size(), 2u);
  for (const auto& snapshot : drained.snapshots) {
    ASSERT_TRUE(snapshot->model);
    ASSERT_TRUE(snapshot->checkpoint->generator);
    EXPECT_NO_THROW(MeshGenerator{*snapshot->checkpoint}.sample(2, 1));
  }
  const Checkpoint file = loadCheckpoint(gan.output);
  ASSERT_TRUE(file.autoencoder && file.generator);
  EXPECT_EQ(file.generator->training.epoch, 3);
  expectSameParameters(file.autoencoder->weights, loadCheckpoint(autoencoder.output).autoencoder->weights);
}

}  // namespace
}  // namespace n3dmm
