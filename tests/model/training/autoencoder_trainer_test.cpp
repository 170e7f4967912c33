// GCC 12 reports a false -Wstringop-overflow inside std::vector<float> copies here (GCC bug 106199).
#pragma GCC diagnostic ignored "-Wstringop-overflow"

#include "model/training/autoencoder_trainer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "model/core/random.h"
#include "model/training/model_export.h"
#include "model/inference/morphable_model.h"
#include "tests/model/training/training_fixtures.h"

namespace n3dmm {
namespace {

using testing::smallDataset;
using testing::tinyArchitecture;

class SingleThread : public ::testing::Test {
 protected:
  void SetUp() override {
    threads_ = torch::get_num_threads();
    torch::set_num_threads(1);
  }
  void TearDown() override { torch::set_num_threads(threads_); }
  int threads_ = 1;
};

using AutoencoderTrainerTest = SingleThread;

// A resumed run ends where the run trained straight through does: weights, validations, learning rate.
void expectTheSameRun(AutoencoderTrainer& straight, AutoencoderTrainer& resumed) {
  auto a = straight.network()->named_parameters();
  auto b = resumed.network()->named_parameters();
  for (const auto& item : a) EXPECT_TRUE(torch::equal(item.value(), b[item.key()])) << item.key();
  EXPECT_EQ(straight.schedule().validationErrorPerEpoch, resumed.schedule().validationErrorPerEpoch);
  EXPECT_DOUBLE_EQ(straight.schedule().learningRate, resumed.schedule().learningRate);
}

TEST_F(AutoencoderTrainerTest, OverfitsSixteenMeshesToNearZeroError) {
  const Dataset dataset = smallDataset(16, 2, 7);
  TrainingOptions options;
  options.epochs = 1200;
  options.learningRateDecay = 1.0;
  AutoencoderTrainer trainer(dataset, tinyArchitecture(), options);
  const double before = trainer.meanError(dataset.train);
  const std::atomic<bool> cancel{false};
  ASSERT_EQ(trainer.run(cancel, nullptr), TrainingOutcome::Finished);
  trainer.restoreBestWeights();
  const double after = trainer.meanError(dataset.train);
  EXPECT_LT(after, 0.05 * before) << "before " << before << " mm, after " << after << " mm";
  EXPECT_LT(after, 0.5);  // millimetres on a 100 mm wide shape
}

// Every ordering variant and the Chebyshev network train through the same loop: the loss falls, runs are
// reproducible, and a random ordering trains differently from the fixed one.
TEST_F(AutoencoderTrainerTest, OrderingAblationsAndChebyshevNetworksTrainReproducibly) {
  const Dataset dataset = smallDataset(32, 4, 9);
  TrainingOptions options;
  options.epochs = 4;
  const std::atomic<bool> cancel{false};
  auto trained = [&](SpiralOrder order, const std::string& convolution) {
    TrainingOptions runOptions = options;
    runOptions.spiralOrder = order;
    Architecture architecture = tinyArchitecture();
    architecture.convolution = convolution;
    auto trainer = std::make_unique<AutoencoderTrainer>(dataset, architecture, runOptions);
    EXPECT_EQ(trainer->run(cancel, nullptr), TrainingOutcome::Finished);
    return trainer;
  };
  const auto fixed = trained(SpiralOrder::Fixed, "spiral");
  for (SpiralOrder order : {SpiralOrder::RandomPerMesh, SpiralOrder::RandomPerEpoch, SpiralOrder::RandomPerMeshAndEpoch}) {
    SCOPED_TRACE(spiralOrderName(order));
    const auto a = trained(order, "spiral"), b = trained(order, "spiral");
    const auto& losses = a->schedule().trainLossPerEpoch;
    EXPECT_LT(losses.back(), losses.front());
    EXPECT_EQ(losses, b->schedule().trainLossPerEpoch);
    EXPECT_NE(losses, fixed->schedule().trainLossPerEpoch);
  }
  const auto cheb = trained(SpiralOrder::Fixed, "cheb");
  EXPECT_LT(cheb->schedule().trainLossPerEpoch.back(), cheb->schedule().trainLossPerEpoch.front());
  Architecture chebArchitecture = tinyArchitecture();
  chebArchitecture.convolution = "cheb";
  TrainingOptions randomOptions = options;
  randomOptions.spiralOrder = SpiralOrder::RandomPerMesh;
  EXPECT_THROW(AutoencoderTrainer(dataset, chebArchitecture, randomOptions), std::invalid_argument);
}

TEST_F(AutoencoderTrainerTest, ResumingGivesTheSameWeightsAsTrainingStraightThrough) {
  const Dataset dataset = smallDataset(40, 4, 3);
  TrainingOptions options;
  options.epochs = 3;
  const std::atomic<bool> cancel{false};
  AutoencoderTrainer straight(dataset, tinyArchitecture(), options);
  ASSERT_EQ(straight.run(cancel, nullptr), TrainingOutcome::Finished);

  AutoencoderTrainer first(dataset, tinyArchitecture(), options);
  ASSERT_EQ(first.run(cancel, nullptr, 1), TrainingOutcome::Finished);
  const TrainingState state = first.trainingState();
  EXPECT_EQ(state.epoch, 1);
  AutoencoderTrainer second(dataset, tinyArchitecture(), options);
  second.resumeFrom(state);
  ASSERT_EQ(second.run(cancel, nullptr), TrainingOutcome::Finished);

  expectTheSameRun(straight, second);
}

// A rule that sees a plateau in every two epochs that do not halve the error: reductions at epochs 3 and
// 5 and the end at epoch 7 unless the network halves its error in two epochs.
ConvergenceRule impatientRule() {
  ConvergenceRule rule;
  rule.minSteps = 8;
  rule.patienceEpochs = 2;
  rule.patienceSteps = 0;
  rule.minImprovement = 0.5;
  rule.maxReductions = 2;
  rule.smoothingSteps = 0;
  rule.maxSteps = 120;  // 40 epochs of 3 steps
  return rule;
}

TEST_F(AutoencoderTrainerTest, RunsUntilTheValidationErrorStopsImprovingAndSaysWhy) {
  Dataset dataset = smallDataset(40, 4, 13);
  splitValidation(dataset, 0.1, 1);
  TrainingOptions options;
  options.convergence = impatientRule();
  ASSERT_EQ(options.epochs, 0) << "training until convergence is the default";
  AutoencoderTrainer trainer(dataset, tinyArchitecture(), options);
  std::vector<TrainingProgress> epochs;
  const std::atomic<bool> cancel{false};
  ASSERT_EQ(trainer.run(cancel, [&](const TrainingProgress& p) { if (p.epochFinished) epochs.push_back(p); }),
            TrainingOutcome::Finished);
  ASSERT_TRUE(trainer.finished());
  const ConvergenceStatus& status = trainer.convergence();
  EXPECT_TRUE(status.stop);
  EXPECT_EQ(trainer.stopReason(), status.reason);
  EXPECT_NE(trainer.stopReason().find("converged"), std::string::npos) << trainer.stopReason();
  EXPECT_EQ(status.reductions, 2);
  EXPECT_EQ(trainer.schedule().epoch, static_cast<int64_t>(epochs.size()));
  EXPECT_LT(trainer.schedule().epoch, 40);
  EXPECT_GE(trainer.schedule().globalStep, 8);
  // Halved twice, no per-epoch decay.
  EXPECT_DOUBLE_EQ(trainer.schedule().learningRate, options.learningRate * 0.25);
  for (const TrainingProgress& p : epochs) EXPECT_TRUE(p.epochsEstimated);
  EXPECT_EQ(epochs.back().epochs, trainer.schedule().epoch);
  // A further run() does nothing: the run is over.
  ASSERT_EQ(trainer.run(cancel, nullptr), TrainingOutcome::Finished);
  EXPECT_EQ(trainer.schedule().epoch, static_cast<int64_t>(epochs.size()));
}

TEST_F(AutoencoderTrainerTest, ResumingARunUntilConvergenceReplaysItsPlateaus) {
  Dataset dataset = smallDataset(40, 4, 13);
  splitValidation(dataset, 0.1, 1);
  TrainingOptions options;
  options.convergence = impatientRule();
  const std::atomic<bool> cancel{false};
  AutoencoderTrainer straight(dataset, tinyArchitecture(), options);
  ASSERT_EQ(straight.run(cancel, nullptr), TrainingOutcome::Finished);
  ASSERT_GE(straight.schedule().epoch, 5);

  AutoencoderTrainer first(dataset, tinyArchitecture(), options);
  ASSERT_EQ(first.run(cancel, nullptr, 4), TrainingOutcome::Finished);
  EXPECT_FALSE(first.finished());
  AutoencoderTrainer second(dataset, tinyArchitecture(), options);
  second.resumeFrom(first.trainingState());
  EXPECT_EQ(second.convergence().reductions, first.convergence().reductions);
  ASSERT_EQ(second.run(cancel, nullptr), TrainingOutcome::Finished);

  expectTheSameRun(straight, second);
  EXPECT_EQ(straight.stopReason(), second.stopReason());
}

TEST_F(AutoencoderTrainerTest, CancelStopsBetweenStepsAndNonFiniteLossKeepsGoodWeights) {
  const Dataset dataset = smallDataset(32, 2, 5);
  TrainingOptions options;
  options.epochs = 2;
  AutoencoderTrainer trainer(dataset, tinyArchitecture(), options);
  const std::atomic<bool> cancelled{true};
  EXPECT_EQ(trainer.run(cancelled, nullptr), TrainingOutcome::Cancelled);
  EXPECT_EQ(trainer.schedule().globalStep, 0);

  TrainingOptions explosive = options;
  explosive.learningRate = 1e12;
  AutoencoderTrainer unstable(dataset, tinyArchitecture(), explosive);
  const std::atomic<bool> cancel{false};
  const TrainingOutcome outcome = unstable.run(cancel, nullptr);
  if (outcome == TrainingOutcome::NonFinite) {
    EXPECT_NE(unstable.lastError().find("loss became"), std::string::npos);
  }
  for (const auto& item : unstable.network()->named_parameters()) {
    EXPECT_TRUE(torch::isfinite(item.value()).all().item<bool>()) << item.key();
  }
}

// The refusal message itself, deterministically: one non-finite coordinate poisons the normalisation and
// so the first batch's loss (the test above checks the text only when its huge learning rate diverges).
TEST_F(AutoencoderTrainerTest, ANonFiniteLossStopsWithAMessageNamingTheEpochAndStepAndKeepsTheWeights) {
  Dataset poisoned = smallDataset(32, 2, 5);
  poisoned.train.positions[5] = NAN;
  TrainingOptions options;
  options.epochs = 2;
  AutoencoderTrainer trainer(poisoned, tinyArchitecture(), options);
  NamedTensors initial;
  for (const auto& item : trainer.network()->named_parameters()) initial.emplace_back(item.key(), item.value().clone());
  const std::atomic<bool> cancel{false};
  ASSERT_EQ(trainer.run(cancel, nullptr), TrainingOutcome::NonFinite);
  EXPECT_EQ(trainer.lastError(), "training stopped: the loss became nan at epoch 1, step 1; the weights of the last "
                                 "finished epoch were kept (try a lower --lr)");
  size_t i = 0;
  for (const auto& item : trainer.network()->named_parameters()) {
    EXPECT_TRUE(torch::equal(item.value(), initial[i++].second)) << item.key();
  }
}

TEST_F(AutoencoderTrainerTest, SavedModelDecodesBitIdenticallyAfterLoading) {
  const Dataset dataset = smallDataset(24, 6, 11);
  TrainingOptions options;
  options.epochs = 2;
  AutoencoderTrainer trainer(dataset, tinyArchitecture(), options);
  const std::atomic<bool> cancel{false};
  ASSERT_EQ(trainer.run(cancel, nullptr), TrainingOutcome::Finished);
  const PcaModel pca = fitPcaBaseline(dataset, trainer.normalisation(), 8);
  auto [checkpoint, evaluation] = exportModel(trainer, dataset, pca, 4, {{"note", "test"}});
  EXPECT_GT(evaluation.network.mean, 0.0);
  EXPECT_GT(evaluation.pca.mean, 0.0);
  EXPECT_EQ(checkpoint.sampleMeshes.count, 4u);

  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("n3dmm-trainer-" + std::to_string(::getpid()) + ".n3dmm");
  saveCheckpoint(path, checkpoint);
  MorphableModel before(checkpoint);
  MorphableModel after = MorphableModel::load(path);
  std::filesystem::remove(path);

  Random random(2);
  std::vector<float> codes(3 * 8);
  for (float& z : codes) z = static_cast<float>(random.normal());
  const std::vector<float> a = before.decode(codes.data(), 3);
  const std::vector<float> b = after.decode(codes.data(), 3);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
  EXPECT_EQ(after.encode(dataset.test.positions.data(), 2), before.encode(dataset.test.positions.data(), 2));
  // The latent statistics describe the training codes.
  const auto& stats = after.checkpoint().autoencoder->latentStatistics;
  EXPECT_EQ(stats.mean.numel(), 8);
  EXPECT_EQ(stats.covariance.sizes(), (std::vector<int64_t>{8, 8}));
  EXPECT_TRUE(torch::allclose(stats.covariance, stats.covariance.t()));
}

}  // namespace
}  // namespace n3dmm
