// GCC 12 reports a false -Wstringop-overflow inside std::vector<float> copies here (GCC bug 106199).
#pragma GCC diagnostic ignored "-Wstringop-overflow"

// End-to-end tests of n3dmm train's length: until convergence by default (with the reason printed and kept
// in the model file), a fixed --epochs, and --resume keeping the run's rule.
#include <gtest/gtest.h>

#include <string>

#include "model/training/checkpoint.h"
#include "tests/app/cli_runner.h"
#include "tests/model/training/training_fixtures.h"

namespace {

using n3dmm::testing::Result;
using n3dmm::testing::run;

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
  const Result trained = run("train" + data_ + " --out " + path("m.n3dmm") +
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
  const Result again = run("train" + data_ + " --out " + path("m.n3dmm") + " --resume");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("training until convergence (at least 30 steps, at most 90;"), std::string::npos)
      << again.output;
  EXPECT_EQ(n3dmm::loadCheckpoint(path("m.n3dmm")).autoencoder->training.globalStep, steps);
}

TEST_F(TrainLengthCliTest, FixedEpochsAndBadLengthsAreRefusedNamingTheOption) {
  const Result fixed = run("train" + data_ + " --out " + path("f.n3dmm") + " --epochs 2");
  ASSERT_EQ(fixed.status, 0) << fixed.output;
  EXPECT_NE(fixed.output.find("training 2 epochs"), std::string::npos) << fixed.output;
  EXPECT_NE(fixed.output.find("stopped after 2 epochs (6 steps): finished the 2 epochs asked for"), std::string::npos)
      << fixed.output;
  // --resume with a new total continues the fixed run.
  const Result more = run("train" + data_ + " --out " + path("f.n3dmm") + " --resume --epochs 3");
  ASSERT_EQ(more.status, 0) << more.output;
  EXPECT_EQ(n3dmm::loadCheckpoint(path("f.n3dmm")).autoencoder->training.epoch, 3);
  EXPECT_EQ(metadataValue(n3dmm::loadCheckpoint(path("f.n3dmm")), "training_length"), "epochs=3");

  const Result backwards = run("train" + data_ + " --out " + path("b.n3dmm") + " --min-steps 100 --max-steps 50");
  EXPECT_EQ(backwards.status, 2);
  EXPECT_NE(backwards.output.find("--max-steps: expected at least --min-steps (100), got 50"), std::string::npos)
      << backwards.output;
  const Result zero = run("train" + data_ + " --out " + path("z.n3dmm") + " --epochs 0");
  EXPECT_EQ(zero.status, 2);
  EXPECT_NE(zero.output.find("--epochs: expected an integer in [1, 1000000]"), std::string::npos) << zero.output;
}

}  // namespace
