// GCC 12 reports a false -Wstringop-overflow inside std::vector<float> copies here (GCC bug 106199).
#pragma GCC diagnostic ignored "-Wstringop-overflow"

// Data-parallel training end to end: n3dmm train and train-gan started as 2 and 3 ranks on 127.0.0.1 (by
// hand and by torchrun) write the weights one process writes, a rank killed mid-run ends the others with
// a message naming it, leaving a save that resumes, and Ctrl+C on one rank stops them all. The ranks synchronise on each other; the tests
// synchronise on what the programs print, never on time.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/format/checkpoint.h"
#include "tests/app/cli_runner.h"
#include "tests/model/distributed/free_port.h"
#include "tests/model/training/training_fixtures.h"

namespace {

using n3dmm::testing::Result;
using n3dmm::testing::run;
using n3dmm::testing::RunningCli;
using n3dmm::testing::freePort;

class DistributedCliTest : public n3dmm::testing::CliFolderTest {
 protected:
  void SetUp() override {
    CliFolderTest::SetUp();
    // 20 training meshes less 2 for validation, batch 5: steps of 5, 5, 5 and 3 meshes, which 3 ranks
    // shard as 2+2+1 and 1+1+1, and 2 ranks as 3+2 and 2+1.
    const n3dmm::Dataset dataset = n3dmm::testing::smallDataset(20, 4, 33);
    n3dmm::writeNeural3dmmDataset(path("spheres"), dataset.templateMesh, {}, dataset.train, dataset.test);
    data_ = " --data " + path("spheres") + " --threads 1 --latent 4 --samples 2 --validation 0.1 --batch 5";
  }

  // The command run as `ranks` processes by hand (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT); their
  // outputs, rank 0's first.
  std::vector<Result> runRanks(const std::string& arguments, int ranks) {
    const std::string rendezvous = "WORLD_SIZE=" + std::to_string(ranks) +
                                   " MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(freePort());
    std::vector<std::unique_ptr<RunningCli>> processes;
    for (int rank = 0; rank < ranks; ++rank) {
      processes.push_back(
          std::make_unique<RunningCli>(arguments, "RANK=" + std::to_string(rank) + " " + rendezvous));
    }
    std::vector<Result> results;
    for (auto& process : processes) results.push_back(process->finish());
    return results;
  }

  // The command (ending in --out) run as `ranks` processes into a file of its own: every rank must
  // succeed and say which it is. Returns the file rank 0 wrote.
  n3dmm::Checkpoint trainOnRanks(const std::string& command, int ranks) {
    const std::string out = path(std::to_string(ranks) + "-ranks.n3dmm");
    const std::vector<Result> results = runRanks(command + out, ranks);
    for (int rank = 0; rank < ranks; ++rank) {
      EXPECT_EQ(results[rank].status, 0) << "rank " << rank << ":\n" << results[rank].output;
      const std::string header = "distributed: rank " + std::to_string(rank) + " of " + std::to_string(ranks) +
                                 " (local 0 of 1), gloo, rendezvous 127.0.0.1:";
      EXPECT_NE(results[rank].output.find(header), std::string::npos) << results[rank].output;
    }
    return n3dmm::loadCheckpoint(out);
  }

  std::string data_;
};

// The largest difference between two files' weights of one part (autoencoder or generator).
double largestDifference(const n3dmm::NamedTensors& a, const n3dmm::NamedTensors& b) {
  EXPECT_EQ(a.size(), b.size());
  double largest = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    EXPECT_EQ(a[i].first, b[i].first);
    largest = std::max(largest, (a[i].second - b[i].second).abs().max().item<double>());
  }
  return largest;
}

// The generator and the critic's weight matrices. The critic's biases are left out: a WGAN critic's
// output bias has no gradient at all (it cancels between real and generated meshes), and the biases
// before it nearly none, so their gradients are rounding noise that Adam (beta1 0) normalises into full
// steps of +-lr whose sign depends on the order of summation. One process on 1 and on 2 threads differs
// there as much (1.8e-4 after these steps) as 2 or 3 ranks do.
n3dmm::NamedTensors withoutCriticBiases(const n3dmm::NamedTensors& weights) {
  n3dmm::NamedTensors kept;
  for (const auto& [name, value] : weights) {
    const bool criticBias = name.rfind("critic.", 0) == 0 && name.size() > 5 && name.substr(name.size() - 5) == ".bias";
    if (!criticBias) kept.emplace_back(name, value);
  }
  return kept;
}

const n3dmm::NamedTensors& autoencoderWeights(const n3dmm::Checkpoint& checkpoint) {
  return checkpoint.autoencoder->weights;
}

TEST_F(DistributedCliTest, TwoAndThreeRanksTrainTheAutoencoderWeightsOfOneProcess) {
  const std::string train = "train" + data_ + " --latent-gan-steps 0 --epochs 3 --save-every 0 --out ";
  const Result single = run(train + path("one.n3dmm"));
  ASSERT_EQ(single.status, 0) << single.output;
  const n3dmm::Checkpoint one = n3dmm::loadCheckpoint(path("one.n3dmm"));
  for (int ranks : {2, 3}) {
    const n3dmm::Checkpoint many = trainOnRanks(train, ranks);
    EXPECT_EQ(many.autoencoder->training.globalStep, one.autoencoder->training.globalStep);
    const double difference = largestDifference(autoencoderWeights(one), autoencoderWeights(many));
    std::printf("[ weights ] %d ranks against one process after %lld steps: largest difference %.3g\n", ranks,
                static_cast<long long>(one.autoencoder->training.globalStep), difference);
    EXPECT_LT(difference, 1e-5) << ranks << " ranks";
  }
}

TEST_F(DistributedCliTest, TwoAndThreeRanksTrainTheGanWeightsOfOneProcess) {
  // Two critic steps per generator step, so that both networks' gradients are summed across ranks; then with
  // the critic's minibatch statistic over groups of 3, which ranks must not split (batches of 5: 3 and 2), and
  // with packs of 2 meshes in batches of 6, which they must not split either.
  for (const std::string grouping : {"", " --minibatch-std 3", " --pack 2"}) {
    std::string data = data_;
    if (grouping == " --pack 2") data.replace(data.find(" --batch 5"), 10, " --batch 6");
    const std::string train = "train-gan" + data + grouping +
                              " --epochs 2 --critic-steps 2 --validation-samples 2 --save-every 0 --out ";
    const Result single = run(train + path("one.n3dmm"));
    ASSERT_EQ(single.status, 0) << single.output;
    const n3dmm::Checkpoint one = n3dmm::loadCheckpoint(path("one.n3dmm"));
    for (int ranks : {2, 3}) {
      const n3dmm::Checkpoint many = trainOnRanks(train, ranks);
      const double difference = largestDifference(withoutCriticBiases(one.generator->weights),
                                                  withoutCriticBiases(many.generator->weights));
      std::printf("[ weights ] GAN%s, %d ranks against one process: largest difference %.3g\n", grouping.c_str(),
                  ranks, difference);
      EXPECT_LT(difference, 1e-5) << ranks << " ranks" << grouping;
    }
  }
}

TEST_F(DistributedCliTest, TorchrunStartsRanksThatTrainTheWeightsOfOneProcess) {
  // Debian 12's torchrun (1.13 on Python 3.11) fails on its own default --redirects/--tee of 0; 1 works.
  const std::string train = "train" + data_ + " --latent-gan-steps 0 --epochs 2 --save-every 0 --out ";
  const Result single = run(train + path("one.n3dmm"));
  ASSERT_EQ(single.status, 0) << single.output;
  RunningCli launched(train + path("torchrun.n3dmm"), "",
                      "torchrun --standalone --redirects 1 --tee 1 --no_python --nproc_per_node 2");
  const Result result = launched.finish();
  ASSERT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find("distributed: rank 1 of 2 (local 1 of 2), gloo"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("launched by torchrun"), std::string::npos) << result.output;
  const double difference = largestDifference(autoencoderWeights(n3dmm::loadCheckpoint(path("one.n3dmm"))),
                                              autoencoderWeights(n3dmm::loadCheckpoint(path("torchrun.n3dmm"))));
  EXPECT_LT(difference, 1e-5);
}

TEST_F(DistributedCliTest, AKilledRankEndsTheOthersWithAMessageNamingItAndTheLastSaveResumes) {
  const std::string model = path("killed.n3dmm");
  const std::string rendezvous = "WORLD_SIZE=3 MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(freePort());
  // Far more epochs than can pass before the kill: rank 0 blocks on its full output pipe long before.
  const std::string train = "train" + data_ + " --latent-gan-steps 0 --epochs 100000 --save-every 1 --out " + model;
  std::vector<std::unique_ptr<RunningCli>> ranks;
  for (int rank = 0; rank < 3; ++rank) {
    ranks.push_back(std::make_unique<RunningCli>(train, "RANK=" + std::to_string(rank) + " " + rendezvous));
  }
  std::string transcript;
  while (const std::optional<std::string> line = ranks[0]->nextLine()) {
    transcript += *line + "\n";
    if (line->rfind("saved " + model + " at epoch 1 ", 0) == 0) break;
  }
  ranks[1]->kill(SIGKILL);
  const Result killed = ranks[1]->finish();
  EXPECT_EQ(killed.status, -1);
  for (int rank : {0, 2}) {
    const Result result = ranks[rank]->finish();
    EXPECT_EQ(result.status, 1) << "rank " << rank << ":\n" << transcript << result.output;
    EXPECT_NE(result.output.find("rank " + std::to_string(rank) + " of 3 lost rank 1 "), std::string::npos)
        << "rank " << rank << ":\n" << result.output;
    EXPECT_NE(result.output.find("holds the last save: start the ranks again with --resume"), std::string::npos)
        << result.output;
  }

  // The last save loads, and resumes (here as one process, with the same global batch) to the weights of a
  // run that was never interrupted.
  const int64_t savedEpoch = n3dmm::loadCheckpoint(model).autoencoder->training.epoch;
  ASSERT_GE(savedEpoch, 1);
  const std::string total = std::to_string(savedEpoch + 1);
  const Result resumed = run("train" + data_ + " --latent-gan-steps 0 --out " + model + " --resume --epochs " + total);
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  const Result straight =
      run("train" + data_ + " --latent-gan-steps 0 --save-every 0 --out " + path("straight.n3dmm") + " --epochs " + total);
  ASSERT_EQ(straight.status, 0) << straight.output;
  EXPECT_LT(largestDifference(autoencoderWeights(n3dmm::loadCheckpoint(model)),
                              autoencoderWeights(n3dmm::loadCheckpoint(path("straight.n3dmm")))),
            1e-5);
}

TEST_F(DistributedCliTest, CtrlCOnOneRankStopsEveryRankAfterTheSameStepAndRankZeroSaves) {
  const std::string model = path("interrupted.n3dmm");
  const std::string rendezvous = "WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(freePort());
  const std::string train = "train" + data_ + " --latent-gan-steps 0 --epochs 100000 --save-every 1 --out " + model;
  RunningCli rank0(train, "RANK=0 " + rendezvous);
  RunningCli rank1(train, "RANK=1 " + rendezvous);
  std::string transcript;
  while (const std::optional<std::string> line = rank0.nextLine()) {
    transcript += *line + "\n";
    if (line->rfind("saved " + model + " at epoch 1 ", 0) == 0) break;
  }
  rank1.kill(SIGINT);  // only rank 1 hears it: the stop travels to rank 0 with the next step's gradients
  const Result first = rank0.finish();
  const Result second = rank1.finish();
  EXPECT_EQ(first.status, 130) << transcript << first.output;
  EXPECT_EQ(second.status, 130) << second.output;
  EXPECT_NE(first.output.find("interrupted: saved " + model), std::string::npos) << first.output;
  const n3dmm::Checkpoint saved = n3dmm::loadCheckpoint(model);
  EXPECT_GE(saved.autoencoder->training.globalStep, 4);
}

}  // namespace
