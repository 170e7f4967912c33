#include "model/training/convergence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace n3dmm {
namespace {

ConvergenceRule smallRule() {
  ConvergenceRule rule;
  rule.minSteps = 100;
  rule.maxSteps = 100000;
  rule.smoothingSteps = 0;
  rule.patienceEpochs = 3;
  rule.patienceSteps = 0;
  rule.maxReductions = 2;
  return rule;
}

TEST(ConvergenceTest, AFlatScoreReducesOnEveryPlateauThenStops) {
  const ConvergenceRule rule = smallRule();
  // Epoch 1 sets the best; epochs 2-4 do not improve (plateau: reduction 1), 5-7 (reduction 2), 8-10: stop.
  std::vector<double> scores;
  ConvergenceStatus status;
  std::vector<int64_t> reductionEpochs;
  for (int epoch = 0; epoch < 30 && !status.stop; ++epoch) {
    scores.push_back(1.0);
    status = assessConvergence(rule, scores, 100);
    if (status.reducedAtLastEpoch) reductionEpochs.push_back(epoch + 1);
  }
  EXPECT_EQ(reductionEpochs, (std::vector<int64_t>{4, 7}));
  EXPECT_TRUE(status.stop);
  EXPECT_EQ(status.epochs, 10);
  EXPECT_EQ(status.reductions, 2);
  EXPECT_EQ(status.bestEpoch, 0);
  EXPECT_NE(status.reason.find("converged"), std::string::npos) << status.reason;
  EXPECT_NE(status.reason.find("2 learning-rate reductions"), std::string::npos) << status.reason;
  // What the first epoch predicted: the end if nothing improves.
  EXPECT_EQ(assessConvergence(rule, {1.0}, 100).earliestStopEpochs, 10);
}

TEST(ConvergenceTest, ImprovementsBelowTheThresholdDoNotCountAndRealOnesRestartThePatience) {
  ConvergenceRule rule = smallRule();
  rule.minImprovement = 0.01;
  // 0.5% better is no improvement: the plateau ends at epoch 4 as for a flat score.
  const ConvergenceStatus tiny = assessConvergence(rule, {1.0, 0.995, 0.99, 0.991}, 100);
  EXPECT_EQ(tiny.reductions, 1);
  EXPECT_TRUE(tiny.reducedAtLastEpoch);
  // A real improvement at epoch 3 moves the plateau to epoch 6.
  const ConvergenceStatus real = assessConvergence(rule, {1.0, 1.0, 0.9, 0.9, 0.9}, 100);
  EXPECT_EQ(real.reductions, 0);
  EXPECT_EQ(real.bestEpoch, 2);
  EXPECT_DOUBLE_EQ(real.best, 0.9);
  EXPECT_EQ(assessConvergence(rule, {1.0, 1.0, 0.9, 0.9, 0.9, 0.9}, 100).reductions, 1);
}

TEST(ConvergenceTest, NeverStopsBeforeTheMinimumOfStepsAndAlwaysAtTheCaps) {
  ConvergenceRule rule = smallRule();
  rule.minSteps = 2000;  // 20 epochs of 100 steps
  std::vector<double> flat(19, 1.0);
  EXPECT_FALSE(assessConvergence(rule, flat, 100).stop);
  flat.push_back(1.0);
  const ConvergenceStatus atMinimum = assessConvergence(rule, flat, 100);
  EXPECT_TRUE(atMinimum.stop);
  EXPECT_EQ(atMinimum.epochs, 20);

  // A score that keeps improving stops at the step cap.
  std::vector<double> improving;
  for (int i = 0; i < 200; ++i) improving.push_back(1.0 / (i + 1));
  rule.maxSteps = 5000;
  const ConvergenceStatus steps = assessConvergence(rule, improving, 100);
  EXPECT_TRUE(steps.stop);
  EXPECT_EQ(steps.epochs, 50);
  EXPECT_EQ(steps.reason, "reached the cap of 5,000 steps");
  // The earliest end: the minimum of steps (200 epochs of 10 steps), the plateaus, the cap.
  EXPECT_EQ(assessConvergence(rule, {1.0}, 10).earliestStopEpochs, 200);
  EXPECT_EQ(assessConvergence(rule, {1.0}, 1000).earliestStopEpochs, 5);
}

TEST(ConvergenceTest, TheScoreIsTheMeanOfTheLastValidationsSoNoiseDoesNotPassForProgress) {
  ConvergenceRule rule = smallRule();
  rule.smoothingSteps = 300;  // the mean of 3 epochs of 100 steps
  EXPECT_EQ(rule.smoothingWindow(100), 3);
  EXPECT_EQ(rule.smoothingWindow(1000), 1);
  // A flat error with alternating noise: one raw value is a new record, but no mean of three is.
  const std::vector<double> noisy = {1.0, 1.1, 0.9, 1.0, 1.1, 0.9, 1.0, 1.1, 0.9};
  ConvergenceRule raw = rule;
  raw.smoothingSteps = 0;
  EXPECT_EQ(assessConvergence(raw, noisy, 100).bestEpoch, 2);
  const ConvergenceStatus smoothed = assessConvergence(rule, noisy, 100);
  EXPECT_EQ(smoothed.bestEpoch, 0);
  EXPECT_EQ(smoothed.reductions, 2);
  // The mean's window starts short: the first epoch's score is its own validation.
  EXPECT_DOUBLE_EQ(assessConvergence(rule, {2.0}, 100).best, 2.0);
  EXPECT_DOUBLE_EQ(assessConvergence(rule, {2.0, 1.0, 0.0}, 100).best, 1.0);
}

TEST(ConvergenceTest, PatienceCountsStepsOnSmallEpochs) {
  ConvergenceRule rule = smallRule();
  rule.patienceSteps = 500;
  EXPECT_EQ(rule.patienceWindow(10), 50);  // 500 steps of 10-step epochs
  EXPECT_EQ(rule.patienceWindow(1000), 3); // at least patienceEpochs
  EXPECT_EQ(rule.patienceWindow(0), 500);
}

TEST(ConvergenceTest, NonFiniteScoresNeverImprove) {
  const ConvergenceRule rule = smallRule();
  const double nan = std::nan("");
  const ConvergenceStatus status = assessConvergence(rule, {nan, 2.0, nan, nan, nan}, 100);
  EXPECT_EQ(status.bestEpoch, 1);
  EXPECT_EQ(status.reductions, 1);
}

TEST(ConvergenceTest, TextRoundTripsAndBadTextIsRefusedByName) {
  ConvergenceRule rule = smallRule();
  rule.minImprovement = 0.0125;
  rule.reductionFactor = 0.3;
  const ConvergenceRule back = ConvergenceRule::fromText(rule.text());
  EXPECT_EQ(back.text(), rule.text());
  EXPECT_EQ(back.minSteps, 100);
  EXPECT_EQ(back.maxReductions, 2);
  EXPECT_DOUBLE_EQ(back.reductionFactor, 0.3);
  auto message = [](const std::string& text) {
    try {
      ConvergenceRule::fromText(text);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("min_steps=ten"), "convergence rule: min_steps: expected a number, got 'ten'");
  EXPECT_EQ(message("patience=3"), "convergence rule: unknown key 'patience'");
  EXPECT_EQ(message("min_steps"), "convergence rule: expected key=value, got 'min_steps'");
  EXPECT_EQ(message("min_steps=10 max_steps=5"),
            "convergence rule: max_steps: expected >= 1 and >= min_steps (10), got 5");
  EXPECT_EQ(message("reduction_factor=1"), "convergence rule: reduction_factor: expected in (0, 1), got 1.000000");
}

TEST(ConvergenceTest, FixedRunsEndAtTheirEpochs) {
  ConvergenceStatus converged;
  converged.stop = true;
  converged.reason = "converged: x";
  converged.earliestStopEpochs = 7;
  EXPECT_FALSE(runFinished(10, 9, converged));
  EXPECT_TRUE(runFinished(10, 10, converged));
  EXPECT_EQ(runStopReason(10, 10, converged), "finished the 10 epochs asked for");
  EXPECT_EQ(runStopReason(10, 3, converged), "");
  EXPECT_TRUE(runFinished(0, 7, converged));
  EXPECT_EQ(runStopReason(0, 7, converged), "converged: x");
  EXPECT_EQ(runEpochs(10, converged), 10);
  EXPECT_EQ(runEpochs(0, converged), 7);
}

}  // namespace
}  // namespace n3dmm
