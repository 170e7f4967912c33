// The explorer's training session, driven as the Train panel drives it: the form, start, pause, resume,
// stop, the per-frame update, and the viewer following the run. Real runs on a small dataset of the
// default synthetic heads.
#include "ui/training_session.h"

#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <thread>

#include "model/data/synthetic_dataset.h"
#include "model/format/checkpoint.h"

namespace n3dmm {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

class TrainingSessionTest : public ::testing::Test {
 protected:
  // One subject, four expressions of 12 frames (frame 9 of each tested): 44 training meshes (2 validation)
  // at batch 16: 3 steps an epoch; 4 test meshes.
  static void SetUpTestSuite() {
    data_ = new fs::path(fs::temp_directory_path() / ("n3dmm-session-data-" + std::to_string(::getpid())));
    SyntheticDatasetOptions options;
    options.subjects = 1;
    options.framesPerSequence = 12;
    options.expressions = {"mouth_open", "eyebrow", "high_smile", "mouth_side"};
    options.seed = 3;
    const Dataset dataset = generateSyntheticDataset(options);
    writeNeural3dmmDataset(*data_, dataset.templateMesh, dataset.attributeNames, dataset.train, dataset.test);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*data_);
    delete data_;
    data_ = nullptr;
  }
  void SetUp() override {
    // One torch thread here and in the run: repeatable, and what a ThreadSanitizer build can check.
    threads_ = torch::get_num_threads();
    torch::set_num_threads(1);
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    folder_ = fs::temp_directory_path() / ("n3dmm-session-" + std::to_string(::getpid()) + "-" + name);
    fs::remove_all(folder_);
    TrainingForm& form = session_.form();
    form.generateDefaultDataset = false;
    form.datasetFolder = data_->string();
    form.latentSize = 8;
    form.untilConvergence = false;
    form.epochs = 2;
    form.threads = 1;
    form.saveEveryEpochs = 0;
    form.output = (folder_ / "runs" / "face.n3dmm").string();  // the folder does not exist yet
  }
  void TearDown() override {
    session_.stop();
    session_.wait();
    fs::remove_all(folder_);
    torch::set_num_threads(threads_);
  }

  // Frames at about 60 Hz until the condition holds; false after the deadline.
  bool framesUntil(const std::function<bool()>& condition, double seconds = 300) {
    const auto start = Clock::now();
    while (!condition()) {
      if (secondsSince(start) > seconds) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(16));
      session_.update(explorer_, settings_);
    }
    return true;
  }

  static fs::path* data_;
  fs::path folder_;
  int threads_ = 1;
  Explorer explorer_;
  ExplorerSettings settings_;
  TrainingSession session_;
};
fs::path* TrainingSessionTest::data_ = nullptr;

TEST_F(TrainingSessionTest, AShortRunFromTheFormFinishesSavesAndJoinsTheRecentFiles) {
  session_.start(explorer_);
  EXPECT_TRUE(session_.active());
  ASSERT_TRUE(framesUntil([&] { return !session_.active(); }));
  ASSERT_EQ(session_.state(), TrainerState::Finished) << session_.message();
  const fs::path output = folder_ / "runs" / "face.n3dmm";
  EXPECT_EQ(session_.finishedModel(), output);
  ASSERT_FALSE(settings_.recentModels.empty());
  EXPECT_EQ(fs::path(settings_.recentModels.front()), fs::absolute(output));
  EXPECT_NE(session_.message().find("face.n3dmm"), std::string::npos) << session_.message();

  // What the panel plots: per-step losses, a validation error per epoch, test errors per snapshot.
  const TrainingCurves& curves = session_.curves();
  EXPECT_EQ(curves.trainLoss.size(), 6u);  // 2 epochs of 3 steps
  EXPECT_EQ(curves.validation.size(), 2u);
  ASSERT_FALSE(curves.networkTestError.empty());
  EXPECT_EQ(curves.networkTestError.size(), curves.pcaTestError.size());
  EXPECT_GT(curves.networkTestError.back().y, 0);
  EXPECT_DOUBLE_EQ(session_.progressFraction(), 1.0);

  // The viewer followed the run to its saved model, and the file opens like any other.
  ASSERT_TRUE(explorer_.hasModel());
  EXPECT_EQ(explorer_.latent().size(), 8);
  EXPECT_NE(explorer_.modelName().find("epoch 2"), std::string::npos) << explorer_.modelName();
  explorer_.openModel(session_.finishedModel());
  EXPECT_EQ(explorer_.model().checkpoint().autoencoder->training.epoch, 2);
  EXPECT_EQ(explorer_.model().checkpoint().sampleMeshes.count, 4u);
}

TEST_F(TrainingSessionTest, PauseHoldsTheStepResumeGoesOnAndStopSavesAtAStepBoundary) {
  session_.form().epochs = 1000;
  session_.start(explorer_);
  ASSERT_TRUE(framesUntil([&] { return session_.latestEvent().has_value(); }));

  session_.pause();
  ASSERT_TRUE(framesUntil([&] { return session_.state() == TrainerState::Paused; }));
  const int64_t pausedAt = session_.latestEvent()->globalStep;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  session_.update(explorer_, settings_);
  EXPECT_EQ(session_.state(), TrainerState::Paused);
  EXPECT_EQ(session_.latestEvent()->globalStep, pausedAt) << "a paused run went on training";

  session_.resume();
  ASSERT_TRUE(framesUntil([&] { return session_.latestEvent()->globalStep > pausedAt; }));

  session_.stop();
  ASSERT_TRUE(framesUntil([&] { return !session_.active(); }));
  EXPECT_EQ(session_.state(), TrainerState::Stopped) << session_.message();
  // Stopped at a step boundary: the saved file holds the last step the panel was told of, far short of
  // the 1000 epochs asked for (the guard of framesUntil, not a time bound, catches a run that goes on).
  const int64_t lastStep = session_.latestEvent()->globalStep;
  EXPECT_EQ(session_.finishedModel(), folder_ / "runs" / "face.n3dmm");
  EXPECT_TRUE(fs::exists(session_.finishedModel()));
  const Checkpoint file = loadCheckpoint(session_.finishedModel());
  const TrainingState& saved = file.autoencoder->training;
  EXPECT_EQ(saved.globalStep, lastStep);
  EXPECT_LT(saved.epoch, 1000);
  EXPECT_FALSE(settings_.recentModels.empty());
}

TEST_F(TrainingSessionTest, TheViewerFollowsOnlyWhenAskedAndKeepsAnOpenedModelOtherwise) {
  explorer_.openModel(fs::path(N3DMM_SOURCE_DIR) / "resources" / "default-face-model.n3dmm");
  session_.setFollowing(false, explorer_);
  session_.form().epochs = 1000;
  session_.start(explorer_);
  ASSERT_TRUE(framesUntil([&] { return session_.latestSnapshot() != nullptr; }));
  EXPECT_EQ(explorer_.latent().size(), 16) << "the viewer left the opened model while not following";
  EXPECT_FALSE(explorer_.modelPath().empty());

  session_.setFollowing(true, explorer_);
  EXPECT_EQ(explorer_.latent().size(), 8);
  EXPECT_NE(explorer_.modelName().find("training: face.n3dmm"), std::string::npos) << explorer_.modelName();
  // The next snapshot replaces the model and keeps the user's slider.
  explorer_.latent().setSliderValue(2, 1.5f);
  explorer_.latent().commitEdit();
  const int64_t shown = session_.latestSnapshot()->epoch;
  ASSERT_TRUE(framesUntil([&] { return session_.latestSnapshot()->epoch > shown; }));
  EXPECT_NE(explorer_.modelName().find("epoch " + std::to_string(session_.latestSnapshot()->epoch)),
            std::string::npos)
      << explorer_.modelName();
  EXPECT_NEAR(explorer_.latent().sliderValue(2), 1.5f, 1e-4f);
}

TEST_F(TrainingSessionTest, ABadFormIsRefusedNamingTheFieldAndNothingStarts) {
  TrainingForm& form = session_.form();
  form.datasetFolder.clear();
  try {
    session_.start(explorer_);
    FAIL() << "started without data";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("dataset"), std::string::npos) << error.what();
  }
  form.datasetFolder = data_->string();
  form.kind = ModelKind::Gan;  // beside the open model, but none is open
  try {
    session_.start(explorer_);
    FAIL() << "a GAN beside no model started";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("beside model"), std::string::npos) << error.what();
  }
  form.kind = ModelKind::Autoencoder;
  form.preset = "enormous";
  EXPECT_THROW(session_.start(explorer_), std::invalid_argument);
  EXPECT_FALSE(session_.started());
  EXPECT_FALSE(fs::exists(folder_ / "runs"));

  // A missing folder passes the form and fails in the run, with the message in the panel.
  form.preset = "simple";
  form.datasetFolder = (folder_ / "no-such-data").string();
  session_.start(explorer_);
  ASSERT_TRUE(framesUntil([&] { return !session_.active(); }));
  EXPECT_EQ(session_.state(), TrainerState::Failed);
  EXPECT_NE(session_.message().find("no-such-data"), std::string::npos) << session_.message();
  EXPECT_TRUE(session_.finishedModel().empty());
}

TEST_F(TrainingSessionTest, ABadSeedOrAnOutputFolderThatCannotBeCreatedIsRefusedAndNothingStarts) {
  TrainingForm& form = session_.form();
  auto refusal = [&]() -> std::string {
    try {
      session_.start(explorer_);
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
    return "(started)";
  };
  form.seed = -1;
  EXPECT_EQ(refusal(), "seed: expected >= 0, got -1");
  form.seed = 1;
  // The output's folder would have to be made inside a regular file.
  fs::create_directories(folder_);
  std::ofstream(folder_ / "plain-file") << "not a folder";
  ASSERT_TRUE(fs::is_regular_file(folder_ / "plain-file"));
  form.output = (folder_ / "plain-file" / "runs" / "face.n3dmm").string();
  const std::string message = refusal();
  EXPECT_EQ(message.rfind("output: cannot create the folder '" + (folder_ / "plain-file" / "runs").string() + "': ", 0),
            0u)
      << message;
  EXPECT_FALSE(session_.started());
  EXPECT_FALSE(session_.active());
}

// Sets an environment variable for the scope, restoring (or removing) it afterwards.
class ScopedEnvironment {
 public:
  ScopedEnvironment(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) previous_ = old;
    if (value) {
      setenv(name, value, 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnvironment() {
    if (previous_) {
      setenv(name_, previous_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> previous_;
};

TEST(TrainingSessionFolderTest, DefaultRunFolderFollowsTheEnvironment) {
  {
    const ScopedEnvironment runs("N3DMM_RUNS_DIR", "/tmp/n3dmm-runs-here");
    EXPECT_EQ(TrainingSession::defaultRunFolder(), fs::path("/tmp/n3dmm-runs-here"));
  }
  const ScopedEnvironment runs("N3DMM_RUNS_DIR", nullptr);
  {
    const ScopedEnvironment data("XDG_DATA_HOME", "/tmp/xdg-data");
    EXPECT_EQ(TrainingSession::defaultRunFolder(), fs::path("/tmp/xdg-data/n3dmm/runs"));
  }
  const ScopedEnvironment data("XDG_DATA_HOME", nullptr);
  const ScopedEnvironment home("HOME", "/home/someone");
  EXPECT_EQ(TrainingSession::defaultRunFolder(), fs::path("/home/someone/.local/share/n3dmm/runs"));
}

}  // namespace
}  // namespace n3dmm
