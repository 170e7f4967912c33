// GCC 12 reports a false -Wstringop-overflow inside std::vector<float> copies here (GCC bug 106199).
#pragma GCC diagnostic ignored "-Wstringop-overflow"

#include "model/training/gan_trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <utility>

#include "model/core/random.h"
#include "model/training/gan_export.h"
#include "model/inference/mesh_generator.h"
#include "model/training/model_export.h"
#include "model/inference/model_sampling.h"
#include "model/metrics/sample_metrics.h"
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

using GanTrainerTest = SingleThread;

// Axis-aligned bounds of every vertex of every mesh.
std::pair<std::array<float, 3>, std::array<float, 3>> bounds(const std::vector<float>& positions) {
  std::array<float, 3> low{INFINITY, INFINITY, INFINITY}, high{-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < positions.size(); ++i) {
    low[i % 3] = std::min(low[i % 3], positions[i]);
    high[i % 3] = std::max(high[i % 3], positions[i]);
  }
  return {low, high};
}

// Finite, and inside the data's box grown by half its size on every side.
void expectSaneMeshes(const std::vector<float>& samples, const std::vector<float>& data) {
  for (size_t i = 0; i < samples.size(); ++i) ASSERT_TRUE(std::isfinite(samples[i])) << "value " << i;
  const auto [low, high] = bounds(data);
  const auto [sampleLow, sampleHigh] = bounds(samples);
  for (int k = 0; k < 3; ++k) {
    const float margin = 0.5f * (high[k] - low[k]);
    EXPECT_GT(sampleLow[k], low[k] - margin) << "axis " << k;
    EXPECT_LT(sampleHigh[k], high[k] + margin) << "axis " << k;
  }
}

// The critic's scores of the meshes (packed as the trainer packs them), and again with mesh 1 moved by 0.5:
// what a score couples to shows in which scores move.
std::pair<torch::Tensor, torch::Tensor> criticScoresBeforeAndAfterMovingMeshOne(GanTrainer& trainer,
                                                                               const torch::Tensor& meshes) {
  const int64_t packing = trainer.options().packing;
  torch::Tensor changed = meshes.clone();
  changed[1] += 0.5;
  return {trainer.critic()->forward(packMeshes(meshes, packing)),
          trainer.critic()->forward(packMeshes(changed, packing))};
}

// Plain; with the minibatch standard deviation, whose group of two couples the samples' gradients; with
// packs of two meshes, whose penalty is per pack ({minibatch group, packing}).
class GanPenaltyTest : public SingleThread, public ::testing::WithParamInterface<std::pair<int, int>> {};

TEST_P(GanPenaltyTest, GradientPenaltyAndItsWeightGradientsMatchFiniteDifferences) {
  const Dataset dataset = smallDataset(4, 1, 2);
  GanOptions options;
  options.minibatchGroup = GetParam().first;
  options.packing = GetParam().second;
  GanTrainer trainer(dataset, tinyArchitecture(), options);
  trainer.critic()->to(torch::kFloat64);
  const auto v = static_cast<int64_t>(dataset.vertexCount());
  torch::manual_seed(5);
  const torch::Tensor points = torch::randn({4, v, 3}, torch::kFloat64);
  const torch::Tensor packed = packMeshes(points, options.packing);  // what the critic reads

  // First order: the critic's input gradient, whose norm the penalty uses.
  const torch::Tensor x = packed.clone().requires_grad_(true);
  const torch::Tensor inputGradient = torch::autograd::grad({trainer.critic()->forward(x).sum()}, {x})[0];
  const double h = 1e-6;
  for (const int64_t index : {int64_t{0}, packed.numel() / 3, packed.numel() - 5}) {
    torch::Tensor plus = packed.clone(), minus = packed.clone();
    plus.view(-1)[index] += h;
    minus.view(-1)[index] -= h;
    torch::NoGradGuard noGrad;
    const double numeric =
        (trainer.critic()->forward(plus).sum() - trainer.critic()->forward(minus).sum()).item<double>() /
        (2 * h);
    EXPECT_NEAR(inputGradient.view(-1)[index].item<double>(), numeric,
                1e-6 * std::max(1.0, std::abs(numeric)));
  }
  const double penalty = trainer.gradientPenalty(points).item<double>();
  const torch::Tensor norms = inputGradient.flatten(1).norm(2, 1);
  EXPECT_NEAR(penalty, (norms - 1).square().mean().item<double>(), 1e-12);

  // Second order: the penalty's gradient in the critic's weights (create_graph through the spiral kernels).
  // The output layer's bias shifts D but not its input gradient, so it is absent from the penalty's graph:
  // its gradient is zero, which the finite differences below must confirm.
  auto parameters = trainer.critic()->named_parameters();
  std::vector<torch::Tensor> weights;
  for (const auto& item : parameters) weights.push_back(item.value());
  const std::vector<torch::Tensor> gradients = torch::autograd::grad(
      {trainer.gradientPenalty(points)}, weights, {}, c10::nullopt, false, /*allow_unused=*/true);
  int checked = 0, unused = 0;
  for (size_t p = 0; p < weights.size(); ++p) {
    if (!gradients[p].defined()) {
      EXPECT_EQ(parameters.keys()[p], "output.bias");
      ++unused;
    }
    torch::Tensor flat = weights[p].view(-1);
    for (const int64_t index : {int64_t{0}, flat.numel() / 2, flat.numel() - 1}) {
      const double original = flat[index].item<double>();
      double values[2];
      for (int side = 0; side < 2; ++side) {
        {
          torch::NoGradGuard noGrad;
          flat[index] = original + (side == 0 ? 1e-5 : -1e-5);
        }
        values[side] = trainer.gradientPenalty(points).item<double>();
      }
      {
        torch::NoGradGuard noGrad;
        flat[index] = original;
      }
      const double numeric = (values[0] - values[1]) / 2e-5;
      const double analytic = gradients[p].defined() ? gradients[p].view(-1)[index].item<double>() : 0.0;
      EXPECT_NEAR(analytic, numeric, 1e-5 * std::max(1.0, std::abs(numeric)))
          << parameters.keys()[p] << "[" << index << "]";
      ++checked;
    }
  }
  EXPECT_GE(checked, 12);
  EXPECT_LE(unused, 1);
}

INSTANTIATE_TEST_SUITE_P(CriticViews, GanPenaltyTest,
                         ::testing::Values(std::pair<int, int>{0, 1}, std::pair<int, int>{2, 1},
                                           std::pair<int, int>{0, 2}));

TEST_F(GanTrainerTest, PacksHoldConsecutiveMeshesSideBySideAndTheCriticReadsThemTogether) {
  const torch::Tensor meshes = torch::arange(4 * 2 * 3, torch::kFloat32).view({4, 2, 3});
  const torch::Tensor packs = packMeshes(meshes, 2);
  ASSERT_EQ(packs.sizes(), (std::vector<int64_t>{2, 2, 6}));
  for (int64_t pack = 0; pack < 2; ++pack) {
    for (int64_t member = 0; member < 2; ++member) {
      EXPECT_TRUE(torch::equal(packs[pack].slice(1, 3 * member, 3 * member + 3), meshes[2 * pack + member]))
          << "pack " << pack << ", mesh " << member;
    }
  }
  EXPECT_TRUE(torch::equal(packMeshes(meshes, 1), meshes));
  EXPECT_THROW(packMeshes(meshes, 3), std::invalid_argument);

  // A packing critic reads 6 channels, scores one value per pack, and a pack's score moves with either mesh.
  const Dataset dataset = smallDataset(6, 1, 2);
  GanOptions options;
  options.packing = 2;
  options.batchSize = 4;
  GanTrainer trainer(dataset, tinyArchitecture(), options);
  torch::NoGradGuard noGrad;
  torch::manual_seed(4);
  const auto v = static_cast<int64_t>(dataset.vertexCount());
  const auto [scores, moved] = criticScoresBeforeAndAfterMovingMeshOne(trainer, torch::randn({4, v, 3}));
  ASSERT_EQ(scores.sizes(), (std::vector<int64_t>{2, 1}));
  EXPECT_NE(moved[0].item<float>(), scores[0].item<float>());
  EXPECT_EQ(moved[1].item<float>(), scores[1].item<float>());
  options.batchSize = 5;
  EXPECT_THROW(GanTrainer(dataset, tinyArchitecture(), options), std::invalid_argument);
}

TEST_F(GanTrainerTest, TheMinibatchDeviationIsEachGroupsMeanFeatureSpreadAndCouplesOnlyItsGroup) {
  const torch::Tensor features = torch::tensor({{1.0, 2.0}, {3.0, 6.0}, {5.0, 6.0}}, torch::kFloat64);
  const torch::Tensor deviation = minibatchDeviation(features, 2);
  ASSERT_EQ(deviation.sizes(), (std::vector<int64_t>{3, 1}));
  // Rows 0 and 1: column spreads 1 and 2 (biased), mean 1.5; row 2 alone: no spread (the root of 1e-8).
  EXPECT_NEAR(deviation[0][0].item<double>(), 1.5, 1e-8);
  EXPECT_NEAR(deviation[1][0].item<double>(), 1.5, 1e-8);
  EXPECT_NEAR(deviation[2][0].item<double>(), 1e-4, 1e-12);

  // A critic's score of one mesh moves with the other mesh of its group, not with a mesh of another group.
  const Dataset dataset = smallDataset(4, 1, 2);
  GanOptions options;
  options.minibatchGroup = 2;
  GanTrainer trainer(dataset, tinyArchitecture(), options);
  torch::NoGradGuard noGrad;
  torch::manual_seed(3);
  const auto v = static_cast<int64_t>(dataset.vertexCount());
  const auto [scores, moved] = criticScoresBeforeAndAfterMovingMeshOne(trainer, torch::randn({4, v, 3}));
  EXPECT_NE(moved[0].item<float>(), scores[0].item<float>());
  EXPECT_EQ(moved[2].item<float>(), scores[2].item<float>());
  EXPECT_EQ(moved[3].item<float>(), scores[3].item<float>());
  EXPECT_EQ(trainer.critic()->named_parameters()["output.weight"].size(1),
            GanTrainer(dataset, tinyArchitecture(), GanOptions()).critic()->named_parameters()["output.weight"].size(1) + 1);
}

TEST_F(GanTrainerTest, ShortRunLowersTheWassersteinEstimateAndBringsSamplesCloser) {
  // A smaller head (170 vertices) keeps the 480 critic steps fast. The untrained generator puts every
  // sample near the mean shape: close on average, but one mode (low coverage).
  const Dataset dataset = smallDataset(128, 64, 7, 8, 12);
  GanOptions options;
  options.epochs = 60;  // 8 critic steps an epoch
  options.batchSize = 16;
  options.criticSteps = 5;
  options.criticWarmupSteps = 40;  // 5 epochs
  options.learningRate = 2e-3;  // the paper's settings but a larger rate: a short run must move
  options.beta1 = 0.0;
  options.beta2 = 0.9;
  options.validationSamples = 64;
  GanTrainer trainer(dataset, tinyArchitecture(), options);
  const SampleMetrics before = trainer.sampleQuality(dataset.test);
  const std::atomic<bool> cancel{false};
  ASSERT_EQ(trainer.run(cancel, nullptr), TrainingOutcome::Finished);
  const std::vector<double>& estimates = trainer.schedule().trainLossPerEpoch;
  ASSERT_EQ(estimates.size(), 60u);
  std::string curve;
  for (double e : estimates) curve += std::to_string(e) + " ";

  // WGAN-GP's estimate first rises while the critic learns to tell the generator's output from the data
  // (critic-only warm-up, then 5 critic steps per generator step), peaks, then falls as the generator
  // catches up. The start is that peak: the first point where the estimate measures the generator rather
  // than an untrained critic.
  const auto peak = std::max_element(estimates.begin(), estimates.begin() + 30);
  const double start = *peak;
  EXPECT_GT(start, 20 * std::abs(estimates.front())) << curve;  // the critic did learn
  EXPECT_GE(peak - estimates.begin(), 5) << "the peak comes after the warm-up's 5 epochs: " << curve;
  double end = 0;
  for (size_t epoch = 50; epoch < 60; ++epoch) end += estimates[epoch] / 10;
  EXPECT_LT(end, 0.5 * start) << curve;

  // The generator's samples spread out over the test meshes: coverage up, matching distance down.
  const SampleMetrics after = trainer.sampleQuality(dataset.test);
  EXPECT_GT(after.coverage, before.coverage + 0.1) << before.coverage << " -> " << after.coverage;
  EXPECT_LT(after.minimumMatchingDistance, 0.9 * before.minimumMatchingDistance)
      << before.minimumMatchingDistance << " -> " << after.minimumMatchingDistance;
  EXPECT_LE(after.nearestNeighbourAccuracy, before.nearestNeighbourAccuracy);
  expectSaneMeshes(trainer.generate(16, 3), dataset.train.positions);
}

TEST_F(GanTrainerTest, TheCriticSeesDeformationsInDataUnitsUnlessAskedForNormalisedOnes) {
  const Dataset dataset = smallDataset(8, 1, 4);
  GanOptions options;
  GanTrainer trainer(dataset, tinyArchitecture(), options);
  const auto v = static_cast<int64_t>(dataset.vertexCount());
  const torch::Tensor ones = torch::ones({1, v, 3});
  const std::vector<float>& deviation = trainer.normalisation().std;
  double sumOfSquares = 0;
  for (float d : deviation) sumOfSquares += static_cast<double>(d) * d;
  const double rms = std::sqrt(sumOfSquares / static_cast<double>(deviation.size()));
  const torch::Tensor seen = trainer.criticInput(ones).contiguous();
  ASSERT_EQ(seen.sizes(), ones.sizes());
  size_t still = 0;
  for (size_t i = 0; i < deviation.size(); ++i) {
    EXPECT_NEAR(seen.data_ptr<float>()[i], deviation[i] / rms, 1e-5) << i;
    if (deviation[i] <= 1e-5f) ++still;
  }
  EXPECT_GT(still, 0u) << "the test heads have coordinates that never move (x = 0 on the midline)";

  options.criticInDataUnits = false;
  GanTrainer normalised(dataset, tinyArchitecture(), options);
  EXPECT_TRUE(torch::equal(normalised.criticInput(ones), ones));
}

TEST_F(GanTrainerTest, RunsUntilTheValidationAccuracyStopsApproachingOneHalf) {
  const Dataset dataset = smallDataset(24, 2, 3);
  GanOptions options;
  ASSERT_EQ(options.epochs, 0) << "training until convergence is the default";
  options.batchSize = 8;
  options.validationSamples = 4;
  options.convergence.minSteps = 6;
  options.convergence.patienceEpochs = 2;
  options.convergence.patienceSteps = 0;
  options.convergence.minImprovement = 0.5;
  options.convergence.smoothingSteps = 0;
  options.convergence.maxSteps = 90;  // 30 epochs
  const std::atomic<bool> cancel{false};
  GanTrainer trainer(dataset, tinyArchitecture(), options);
  ASSERT_EQ(trainer.run(cancel, nullptr), TrainingOutcome::Finished);
  ASSERT_TRUE(trainer.finished());
  EXPECT_NE(trainer.stopReason().find("converged"), std::string::npos) << trainer.stopReason();
  EXPECT_EQ(trainer.convergence().reductions, 0);  // a GAN keeps its learning rates
  EXPECT_LT(trainer.schedule().epoch, 30);
  EXPECT_GE(trainer.schedule().globalStep, 6);
}

TEST_F(GanTrainerTest, ResumingGivesTheSameWeightsAsTrainingStraightThrough) {
  const Dataset dataset = smallDataset(24, 2, 3);
  GanOptions options;
  options.epochs = 2;
  options.batchSize = 8;
  options.criticSteps = 2;  // 3 steps an epoch: the generator's turns straddle the epoch boundary
  options.criticWarmupSteps = 1;
  options.generatorLearningRate = 3e-4;
  options.validationSamples = 4;
  options.minibatchGroup = 3;  // batches of 8: groups of 3, 3 and 2
  options.generatorAverage = 0.5;
  const std::atomic<bool> cancel{false};
  for (const int packing : {1, 2}) {
    SCOPED_TRACE(packing == 1 ? "meshes alone" : "packs of two (groups of 3 packs)");
    options.packing = packing;
    GanTrainer straight(dataset, tinyArchitecture(), options);
    ASSERT_EQ(straight.run(cancel, nullptr), TrainingOutcome::Finished);
    EXPECT_FALSE(straight.isGeneratorStep(0));  // warm-up
    EXPECT_FALSE(straight.isGeneratorStep(1));
    EXPECT_TRUE(straight.isGeneratorStep(2));
    EXPECT_FALSE(straight.isGeneratorStep(3));
    EXPECT_TRUE(straight.isGeneratorStep(4));

    GanTrainer first(dataset, tinyArchitecture(), options);
    ASSERT_EQ(first.run(cancel, nullptr, 1), TrainingOutcome::Finished);
    const TrainingState state = first.trainingState();
    EXPECT_EQ(state.epoch, 1);
    EXPECT_EQ(state.globalStep, 3);
    // The run's options travel with its state: a resume with other settings still continues the same run.
    GanOptions other = options;
    other.criticSteps = 3;
    other.criticWarmupSteps = 0;
    other.gradientPenalty = 1;
    other.generatorLearningRate = 0;
    other.learningRate = 1e-3;
    other.minibatchGroup = 0;  // another critic: the resume builds the run's own
    other.packing = 3 - packing;
    other.generatorAverage = 0;
    GanTrainer second(dataset, tinyArchitecture(), other);
    second.resumeFrom(state);
    EXPECT_EQ(second.options().minibatchGroup, 3);
    EXPECT_EQ(second.options().packing, packing);
    EXPECT_EQ(second.options().criticSteps, 2);
    EXPECT_EQ(second.options().criticWarmupSteps, 1);
    EXPECT_EQ(second.options().gradientPenalty, 10);
    EXPECT_EQ(second.options().learningRate, options.learningRate);
    EXPECT_EQ(second.options().generatorLearningRate, 3e-4);
    EXPECT_EQ(second.options().generatorAverage, 0.5);
    ASSERT_EQ(second.run(cancel, nullptr), TrainingOutcome::Finished);

    for (const bool sampled : {true, false}) {
      SCOPED_TRACE(sampled ? "the averaged generator" : "the trained generator");
      const NamedTensors a = sampled ? straight.currentWeights() : straight.trainedWeights();
      const NamedTensors b = sampled ? second.currentWeights() : second.trainedWeights();
      ASSERT_EQ(a.size(), b.size());
      for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i].second, b[i].second)) << a[i].first;
    }
    EXPECT_EQ(straight.schedule().trainLossPerEpoch, second.schedule().trainLossPerEpoch);
    EXPECT_EQ(straight.schedule().validationErrorPerEpoch, second.schedule().validationErrorPerEpoch);
  }
}

TEST_F(GanTrainerTest, TheKeptGeneratorIsTheRunningAverageOfTheTrainedOne) {
  const Dataset dataset = smallDataset(24, 2, 13);
  GanOptions options;
  options.epochs = 6;
  options.batchSize = 4;
  options.criticSteps = 2;
  options.criticWarmupSteps = 2;
  options.learningRate = 1e-3;
  options.validationSamples = 4;
  options.generatorAverage = 0.8;
  GanTrainer trainer(dataset, tinyArchitecture(), options);
  // The average by hand: after the n-th generator step it moves towards the trained weights by
  // 1 - min(0.8, (1 + n) / (10 + n)).
  std::vector<torch::Tensor> expected;
  for (const auto& p : trainer.generator()->parameters()) expected.push_back(p.detach().to(torch::kFloat64));
  int64_t updates = 0;
  const std::atomic<bool> cancel{false};
  ASSERT_EQ(trainer.run(cancel,
                        [&](const TrainingProgress& progress) {
                          if (progress.epochFinished || !trainer.isGeneratorStep(trainer.schedule().globalStep - 1))
                            return;
                          ++updates;
                          const double decay = std::min(0.8, (1.0 + updates) / (10.0 + updates));
                          const auto trained = trainer.generator()->parameters();
                          for (size_t i = 0; i < expected.size(); ++i)
                            expected[i] = decay * expected[i] + (1 - decay) * trained[i].detach().to(torch::kFloat64);
                        }),
            TrainingOutcome::Finished);
  EXPECT_EQ(updates, (trainer.schedule().globalStep - 2) / 2);
  ASSERT_GT(updates, 10);
  const NamedTensors kept = withoutPrefix(trainer.currentWeights(), kGeneratorPrefix);
  const NamedTensors trained = withoutPrefix(trainer.trainedWeights(), kGeneratorPrefix);
  ASSERT_EQ(kept.size(), expected.size());
  double largestStep = 0;
  for (size_t i = 0; i < kept.size(); ++i) {
    EXPECT_TRUE(torch::allclose(kept[i].second.to(torch::kFloat64), expected[i], 1e-5, 1e-6)) << kept[i].first;
    largestStep = std::max(largestStep, (kept[i].second - trained[i].second).abs().max().item<double>());
  }
  EXPECT_GT(largestStep, 1e-4) << "the average lags the trained weights";
  // What is validated and sampled is the average; the file keeps it.
  const PcaModel pca = fitPcaBaseline(dataset, trainer.normalisation(), 4);
  const std::vector<float> fromFile =
      MeshGenerator(exportGenerator(trainer, dataset, nullptr, pca, 0, {}, /*bestEpoch=*/false)).sample(3, 5);
  const std::vector<float> generated = trainer.generate(3, 5);
  ASSERT_EQ(fromFile.size(), generated.size());
  for (size_t i = 0; i < generated.size(); ++i) ASSERT_NEAR(fromFile[i], generated[i], 1e-4) << i;
}

TEST_F(GanTrainerTest, CancelStopsBetweenStepsAndNonFiniteLossKeepsTheLastGoodWeights) {
  const Dataset dataset = smallDataset(16, 2, 5);
  GanOptions options;
  options.epochs = 2;
  options.batchSize = 8;
  options.validationSamples = 4;
  GanTrainer trainer(dataset, tinyArchitecture(), options);
  const std::atomic<bool> cancelled{true};
  EXPECT_EQ(trainer.run(cancelled, nullptr), TrainingOutcome::Cancelled);
  EXPECT_EQ(trainer.schedule().globalStep, 0);

  // One non-finite coordinate poisons the normalisation and so every batch: the first critic step fails.
  Dataset poisoned = dataset;
  poisoned.train.positions[5] = NAN;
  GanTrainer unstable(poisoned, tinyArchitecture(), options);
  const NamedTensors initial = unstable.currentWeights();
  const std::atomic<bool> cancel{false};
  ASSERT_EQ(unstable.run(cancel, nullptr), TrainingOutcome::NonFinite);
  EXPECT_NE(unstable.lastError().find("critic loss became"), std::string::npos) << unstable.lastError();
  const NamedTensors after = unstable.currentWeights();
  for (size_t i = 0; i < after.size(); ++i)
    EXPECT_TRUE(torch::equal(initial[i].second, after[i].second)) << after[i].first;
}

TEST_F(GanTrainerTest, GeneratorBesideAnAutoencoderSamplesEveryRouteAfterSavingAndLoading) {
  const Dataset dataset = smallDataset(24, 6, 11);
  TrainingOptions autoencoderOptions;
  autoencoderOptions.epochs = 1;
  AutoencoderTrainer autoencoder(dataset, tinyArchitecture(), autoencoderOptions);
  const std::atomic<bool> cancel{false};
  ASSERT_EQ(autoencoder.run(cancel, nullptr), TrainingOutcome::Finished);
  const PcaModel pca = fitPcaBaseline(dataset, autoencoder.normalisation(), 8);
  const Checkpoint base = exportModel(autoencoder, dataset, pca, 2, {}).first;

  GanOptions options;
  options.epochs = 1;
  options.batchSize = 8;
  options.validationSamples = 4;
  const SharedStructure shared = sharedStructureOf(base);
  GanTrainer gan(dataset, tinyArchitecture(4), options, &shared);
  ASSERT_EQ(gan.run(cancel, nullptr), TrainingOutcome::Finished);
  const Checkpoint both = exportGenerator(gan, dataset, &base, pca, 2, {{"note", "test"}});
  ASSERT_TRUE(both.autoencoder && both.generator && both.pca);
  EXPECT_EQ(both.generator->architecture.latentSize, 4);

  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("n3dmm-gan-" + std::to_string(::getpid()) + ".n3dmm");
  saveCheckpoint(path, both);
  const Checkpoint loaded = loadCheckpoint(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(loaded.autoencoder && loaded.generator);
  EXPECT_EQ(defaultSampleSource(loaded), SampleSource::Generator);

  const std::vector<float> before = MeshGenerator(both).sample(3, 7);
  const std::vector<float> after = MeshGenerator(loaded).sample(3, 7);
  ASSERT_EQ(before.size(), 3 * dataset.vertexCount() * 3);
  EXPECT_EQ(std::memcmp(before.data(), after.data(), before.size() * sizeof(float)), 0);
  for (const SampleSource source :
       {SampleSource::Generator, SampleSource::AutoencoderGaussian, SampleSource::Pca}) {
    SCOPED_TRACE(sampleSourceName(source));
    const std::vector<float> samples = drawSamples(loaded, source, 5, 1);
    ASSERT_EQ(samples.size(), 5 * dataset.vertexCount() * 3);
    expectSaneMeshes(samples, dataset.train.positions);
    EXPECT_EQ(samples, drawSamples(loaded, source, 5, 1));
    EXPECT_NE(samples, drawSamples(loaded, source, 5, 2));
  }
  // A warm start reproduces the autoencoder's Gaussian sampling through the prior N(0, I).
  GanTrainer warm(dataset, tinyArchitecture(), options, &shared);
  warm.initialiseGenerator(*base.autoencoder);
  const std::vector<float> generated = warm.generate(4, 9);
  const std::vector<float> decoded = drawSamples(base, SampleSource::AutoencoderGaussian, 4, 9);
  ASSERT_EQ(generated.size(), decoded.size());
  double largest = 0;
  for (size_t i = 0; i < generated.size(); ++i)
    largest = std::max<double>(largest, std::abs(generated[i] - decoded[i]));
  EXPECT_LT(largest, 1e-3);  // data units: millimetres on a 100 mm shape
  EXPECT_THROW(gan.initialiseGenerator(*base.autoencoder), std::runtime_error);  // latent 4 against 8

  Checkpoint generatorOnly = exportGenerator(gan, dataset, nullptr, pca, 2, {});
  generatorOnly.pca.reset();
  EXPECT_FALSE(canSample(generatorOnly, SampleSource::AutoencoderGaussian));
  EXPECT_THROW(drawSamples(generatorOnly, SampleSource::Pca, 1, 1), std::runtime_error);
  EXPECT_THROW(MeshGenerator{base}, std::runtime_error);
}

}  // namespace
}  // namespace n3dmm
