// GCC 12 reports a false -Wstringop-overflow inside std::vector<float> copies here (GCC bug 106199).
#pragma GCC diagnostic ignored "-Wstringop-overflow"

// End-to-end tests of n3dmm train's length: until convergence by default (with the reason printed and kept
// in the model file), a fixed --epochs, --resume keeping the run's rule, and a run killed with SIGKILL.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "model/format/checkpoint.h"
#include "tests/app/cli_runner.h"
#include "tests/model/training/training_fixtures.h"

namespace {

using n3dmm::testing::Result;
using n3dmm::testing::run;
using n3dmm::testing::RunningCli;

using TrainCliTest = n3dmm::testing::CliFolderTest;

std::string metadataValue(const n3dmm::Checkpoint& checkpoint, const std::string& key) {
  for (const auto& [name, value] : checkpoint.metadata) {
    if (name == key) return value;
  }
  return "(none)";
}

class TrainLengthCliTest : public TrainCliTest {
 protected:
  void SetUp() override {
    TrainCliTest::SetUp();
    const n3dmm::Dataset dataset = n3dmm::testing::smallDataset(40, 4, 21);
    n3dmm::writeNeural3dmmDataset(path("spheres"), dataset.templateMesh, {}, dataset.train, dataset.test);
    data_ = " --data " + path("spheres") + " --threads 1 --latent 4 --samples 2 --validation 0.1";
  }
  std::string data_;
};

TEST_F(TrainLengthCliTest, TrainsUntilConvergenceByDefaultAndSaysWhyItStopped) {
  // 36 training meshes, batch 16: 3 steps an epoch; a 6-step patience is 5 epochs (the minimum).
  const Result trained = run("train" + data_ + " --latent-gan-steps 0 --out " + path("m.n3dmm") +
                             " --min-steps 30 --max-steps 90 --patience 6 --save-every 0");
  ASSERT_EQ(trained.status, 0) << trained.output;
  EXPECT_NE(trained.output.find("training until convergence (at least 30 steps, at most 90; patience 6 steps"),
            std::string::npos)
      << trained.output;
  const size_t stopped = trained.output.find("stopped after ");
  ASSERT_NE(stopped, std::string::npos) << trained.output;
  const std::string line = trained.output.substr(stopped, trained.output.find('\n', stopped) - stopped);
  const bool converged = line.find(": converged: the validation score has not improved") != std::string::npos;
  const bool capped = line.find(": reached the cap of 90 steps") != std::string::npos;
  EXPECT_TRUE(converged || capped) << line;
  const n3dmm::Checkpoint model = n3dmm::loadCheckpoint(path("m.n3dmm"));
  const int64_t steps = model.autoencoder->training.globalStep;
  EXPECT_GE(steps, 30);
  EXPECT_LE(steps, 90);
  EXPECT_EQ(line.find("stopped after " + std::to_string(model.autoencoder->training.epoch) + " epochs (" +
                      std::to_string(steps) + " steps): "),
            0u)
      << line;
  EXPECT_EQ("stopped after " + std::to_string(model.autoencoder->training.epoch) + " epochs (" +
                std::to_string(steps) + " steps): " + metadataValue(model, "stop_reason"),
            line);
  EXPECT_NE(metadataValue(model, "training_length").find("min_steps=30 max_steps=90"), std::string::npos);

  // A resumed run that has already stopped keeps its rule and does not train further.
  const Result again = run("train" + data_ + " --latent-gan-steps 0 --out " + path("m.n3dmm") + " --resume");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("training until convergence (at least 30 steps, at most 90;"), std::string::npos)
      << again.output;
  EXPECT_EQ(n3dmm::loadCheckpoint(path("m.n3dmm")).autoencoder->training.globalStep, steps);
}

TEST_F(TrainLengthCliTest, FixedEpochsAndBadLengthsAreRefusedNamingTheOption) {
  const Result fixed = run("train" + data_ + " --latent-gan-steps 0 --out " + path("f.n3dmm") + " --epochs 2");
  ASSERT_EQ(fixed.status, 0) << fixed.output;
  EXPECT_NE(fixed.output.find("training 2 epochs"), std::string::npos) << fixed.output;
  EXPECT_NE(fixed.output.find("stopped after 2 epochs (6 steps): finished the 2 epochs asked for"), std::string::npos)
      << fixed.output;
  // --resume with a new total continues the fixed run.
  const Result more = run("train" + data_ + " --latent-gan-steps 0 --out " + path("f.n3dmm") + " --resume --epochs 3");
  ASSERT_EQ(more.status, 0) << more.output;
  EXPECT_EQ(n3dmm::loadCheckpoint(path("f.n3dmm")).autoencoder->training.epoch, 3);
  EXPECT_EQ(metadataValue(n3dmm::loadCheckpoint(path("f.n3dmm")), "training_length"), "epochs=3");

  const Result backwards = run("train" + data_ + " --latent-gan-steps 0 --out " + path("b.n3dmm") + " --min-steps 100 --max-steps 50");
  EXPECT_EQ(backwards.status, 2);
  EXPECT_NE(backwards.output.find("n3dmm train: --max-steps: expected at least --min-steps (100), got 50"),
            std::string::npos)
      << backwards.output;
  const Result zero = run("train" + data_ + " --latent-gan-steps 0 --out " + path("z.n3dmm") + " --epochs 0");
  EXPECT_EQ(zero.status, 2);
  EXPECT_NE(zero.output.find("--epochs: expected an integer in [1, 1000000]"), std::string::npos) << zero.output;
}

}  // namespace

namespace {

// "saved FILE at epoch K (S steps)" -> K, or -1 for any other line.
int savedEpochIn(const std::string& line, const std::string& file) {
  const std::string prefix = "saved " + file + " at epoch ";
  if (line.rfind(prefix, 0) != 0) return -1;
  return std::atoi(line.c_str() + prefix.size());
}

TEST_F(TrainLengthCliTest, KilledWithSigkillLosesAtMostTheEpochsSinceItsLastSaveAndResumesExactly) {
  // 2000 epochs would take minutes: the run is killed long before, right after it reports its second save
  // (the reports are the only synchronisation; the length is a guard should they never come).
  const std::string model = path("killed.n3dmm");
  int lastReported = -1;
  std::string transcript;
  {
    RunningCli training("train" + data_ + " --latent-gan-steps 0 --out " + model + " --epochs 2000 --save-every 1");
    while (const std::optional<std::string> line = training.nextLine()) {
      transcript += *line + "\n";
      const int epoch = savedEpochIn(*line, model);
      if (epoch < 0) continue;
      lastReported = epoch;
      if (epoch == 2) training.kill(SIGKILL);
    }
    const int status = training.wait();
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << transcript;
  }
  ASSERT_GE(lastReported, 2) << transcript;

  // The file is the last save reported, or the one after it if the kill came between that save's rename
  // and its report: never a partial file, never older than what was reported.
  const n3dmm::Checkpoint killed = n3dmm::loadCheckpoint(model);
  const int64_t savedEpoch = killed.autoencoder->training.epoch;
  EXPECT_TRUE(savedEpoch == lastReported || savedEpoch == lastReported + 1)
      << "saved epoch " << savedEpoch << ", last reported " << lastReported << "\n" << transcript;
  EXPECT_EQ(killed.autoencoder->training.trainLossPerEpoch.size(), static_cast<size_t>(savedEpoch));
  std::printf("[ killed ] SIGKILL after the report of epoch 2's save: last report epoch %d, the file holds epoch %lld\n",
              lastReported, static_cast<long long>(savedEpoch));

  // --resume continues from the saved epoch to the same weights as a run never killed.
  const int total = static_cast<int>(savedEpoch) + 2;
  const Result resumed = run("train" + data_ + " --latent-gan-steps 0 --out " + model + " --resume --epochs " + std::to_string(total));
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming at epoch " + std::to_string(savedEpoch + 1)), std::string::npos)
      << resumed.output;
  const Result straight = run("train" + data_ + " --latent-gan-steps 0 --out " + path("straight.n3dmm") + " --epochs " +
                              std::to_string(total) + " --save-every 1");
  ASSERT_EQ(straight.status, 0) << straight.output;
  const n3dmm::Checkpoint a = n3dmm::loadCheckpoint(model);
  const n3dmm::Checkpoint b = n3dmm::loadCheckpoint(path("straight.n3dmm"));
  EXPECT_EQ(a.autoencoder->training.epoch, total);
  EXPECT_EQ(a.autoencoder->training.trainLossPerEpoch, b.autoencoder->training.trainLossPerEpoch);
  ASSERT_EQ(a.autoencoder->weights.size(), b.autoencoder->weights.size());
  for (size_t i = 0; i < a.autoencoder->weights.size(); ++i) {
    EXPECT_EQ(a.autoencoder->weights[i].first, b.autoencoder->weights[i].first);
    EXPECT_TRUE(torch::equal(a.autoencoder->weights[i].second, b.autoencoder->weights[i].second))
        << a.autoencoder->weights[i].first;
  }
  // The next write of the file removed any temporary file the killed writer left.
  for (const auto& entry : std::filesystem::directory_iterator(directory_)) {
    EXPECT_EQ(entry.path().filename().string().find(".killed.n3dmm.tmp."), std::string::npos) << entry.path();
  }
}

TEST_F(TrainLengthCliTest, CtrlCDuringTheLatentGanKeepsItsGeneratorSoFarAndWritesTheFile) {
  // 50,000 steps would take minutes: Ctrl+C comes right after the first progress report.
  const std::string model = path("latent.n3dmm");
  std::string transcript;
  RunningCli training("train" + data_ + " --epochs 1 --latent-gan-steps 50000 --out " + model);
  bool interrupted = false;
  while (const std::optional<std::string> line = training.nextLine()) {
    transcript += *line + "\n";
    if (!interrupted && line->rfind("latent GAN: step 2000/50000", 0) == 0) {
      training.kill(SIGINT);
      interrupted = true;
    }
  }
  const int status = training.wait();
  ASSERT_TRUE(interrupted) << transcript;
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << transcript;
  EXPECT_NE(transcript.find("(stopped early by Ctrl+C; the generator so far is kept)"), std::string::npos)
      << transcript;
  EXPECT_NE(transcript.find("saved " + model), std::string::npos) << transcript;
  const n3dmm::Checkpoint saved = n3dmm::loadCheckpoint(model);
  ASSERT_TRUE(saved.autoencoder && saved.autoencoder->latentGan);
  EXPECT_EQ(saved.autoencoder->training.epoch, 1);
}

}  // namespace
