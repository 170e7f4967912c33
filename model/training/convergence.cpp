#include "model/training/convergence.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace n3dmm {
namespace {

int64_t ceilDivide(int64_t a, int64_t b) {
  return (a + b - 1) / b;
}

std::string withThousands(int64_t value) {
  std::string digits = std::to_string(value);
  for (int i = static_cast<int>(digits.size()) - 3; i > 0; i -= 3) digits.insert(static_cast<size_t>(i), ",");
  return digits;
}

}  // namespace

void ConvergenceRule::validate() const {
  auto fail = [](const std::string& field, const std::string& expected) {
    throw std::invalid_argument("convergence rule: " + field + ": expected " + expected);
  };
  if (minSteps < 0) fail("min_steps", ">= 0, got " + std::to_string(minSteps));
  if (maxSteps < 1 || maxSteps < minSteps) {
    fail("max_steps", ">= 1 and >= min_steps (" + std::to_string(minSteps) + "), got " + std::to_string(maxSteps));
  }
  if (smoothingSteps < 0) fail("smoothing_steps", ">= 0, got " + std::to_string(smoothingSteps));
  if (patienceEpochs < 1) fail("patience_epochs", ">= 1, got " + std::to_string(patienceEpochs));
  if (patienceSteps < 0) fail("patience_steps", ">= 0, got " + std::to_string(patienceSteps));
  if (!(minImprovement >= 0 && minImprovement < 1)) fail("min_improvement", "in [0, 1), got " + std::to_string(minImprovement));
  if (!(reductionFactor > 0 && reductionFactor < 1)) {
    fail("reduction_factor", "in (0, 1), got " + std::to_string(reductionFactor));
  }
  if (maxReductions < 0) fail("max_reductions", ">= 0, got " + std::to_string(maxReductions));
}

std::string ConvergenceRule::text() const {
  std::ostringstream out;
  out.precision(17);
  out << "min_steps=" << minSteps << " max_steps=" << maxSteps << " smoothing_steps=" << smoothingSteps
      << " patience_epochs=" << patienceEpochs << " patience_steps=" << patienceSteps
      << " min_improvement=" << minImprovement << " reduction_factor=" << reductionFactor
      << " max_reductions=" << maxReductions;
  return out.str();
}

ConvergenceRule ConvergenceRule::fromText(const std::string& text) {
  ConvergenceRule rule;
  std::istringstream in(text);
  std::string pair;
  while (in >> pair) {
    const size_t equals = pair.find('=');
    if (equals == std::string::npos) throw std::invalid_argument("convergence rule: expected key=value, got '" + pair + "'");
    const std::string key = pair.substr(0, equals), value = pair.substr(equals + 1);
    size_t used = 0;
    double number = 0;
    try {
      number = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != value.size() || value.empty() || !std::isfinite(number)) {
      throw std::invalid_argument("convergence rule: " + key + ": expected a number, got '" + value + "'");
    }
    if (key == "min_steps") rule.minSteps = static_cast<int64_t>(number);
    else if (key == "max_steps") rule.maxSteps = static_cast<int64_t>(number);
    else if (key == "smoothing_steps") rule.smoothingSteps = static_cast<int64_t>(number);
    else if (key == "patience_epochs") rule.patienceEpochs = static_cast<int>(number);
    else if (key == "patience_steps") rule.patienceSteps = static_cast<int64_t>(number);
    else if (key == "min_improvement") rule.minImprovement = number;
    else if (key == "reduction_factor") rule.reductionFactor = number;
    else if (key == "max_reductions") rule.maxReductions = static_cast<int>(number);
    else throw std::invalid_argument("convergence rule: unknown key '" + key + "'");
  }
  rule.validate();
  return rule;
}

int64_t ConvergenceRule::patienceWindow(int64_t stepsPerEpoch) const {
  return std::max<int64_t>(patienceEpochs, ceilDivide(patienceSteps, std::max<int64_t>(1, stepsPerEpoch)));
}

int64_t ConvergenceRule::smoothingWindow(int64_t stepsPerEpoch) const {
  return std::max<int64_t>(1, ceilDivide(smoothingSteps, std::max<int64_t>(1, stepsPerEpoch)));
}

ConvergenceStatus assessConvergence(const ConvergenceRule& rule, const std::vector<double>& scores,
                                    int64_t stepsPerEpoch) {
  stepsPerEpoch = std::max<int64_t>(1, stepsPerEpoch);
  const int64_t window = rule.patienceWindow(stepsPerEpoch);
  const auto smoothing = static_cast<size_t>(rule.smoothingWindow(stepsPerEpoch));
  ConvergenceStatus status;
  int64_t lastEvent = -1;  // the last epoch that improved or reduced the learning rate
  double windowSum = 0;    // of the finite ones among the last `smoothing` validations
  size_t windowNonFinite = 0;
  auto slide = [&](double value, int direction) {
    if (std::isfinite(value)) {
      windowSum += direction * value;
    } else {
      windowNonFinite = direction > 0 ? windowNonFinite + 1 : windowNonFinite - 1;
    }
  };
  for (size_t index = 0; index < scores.size() && !status.stop; ++index) {
    const auto epoch = static_cast<int64_t>(index);
    slide(scores[index], 1);
    if (index >= smoothing) slide(scores[index - smoothing], -1);
    const double score = windowNonFinite > 0 ? std::nan("")
                                             : windowSum / static_cast<double>(std::min(index + 1, smoothing));
    status.epochs = epoch + 1;
    status.reducedAtLastEpoch = false;
    const bool improved =
        std::isfinite(score) && (status.bestEpoch < 0 || score < status.best * (1 - rule.minImprovement));
    bool plateauEnded = false;
    if (improved) {
      status.best = score;
      status.bestEpoch = epoch;
      lastEvent = epoch;
    } else if (epoch - lastEvent >= window) {
      if (status.reductions < rule.maxReductions) {
        ++status.reductions;
        status.reducedAtLastEpoch = true;
        lastEvent = epoch;
      } else {
        plateauEnded = true;
      }
    }
    const int64_t steps = status.epochs * stepsPerEpoch;
    if (steps < rule.minSteps) continue;
    char reason[320];
    if (plateauEnded) {
      std::snprintf(reason, sizeof reason,
                    "converged: the validation score has not improved by %.2g%% for %lld epochs (%s steps) "
                    "after %d learning-rate reduction%s; best %.6g (mean of %zu epochs) at epoch %lld",
                    100 * rule.minImprovement, static_cast<long long>(window),
                    withThousands(window * stepsPerEpoch).c_str(), status.reductions,
                    status.reductions == 1 ? "" : "s", status.best, smoothing,
                    static_cast<long long>(status.bestEpoch + 1));
    } else if (steps >= rule.maxSteps) {
      std::snprintf(reason, sizeof reason, "reached the cap of %s steps", withThousands(rule.maxSteps).c_str());
    } else {
      continue;
    }
    status.stop = true;
    status.reason = reason;
  }
  if (status.stop) {
    status.earliestStopEpochs = status.epochs;
  } else {
    const int64_t plateauEnd = lastEvent + 1 + window * (rule.maxReductions - status.reductions + 1);
    const int64_t cap = ceilDivide(rule.maxSteps, stepsPerEpoch);
    status.earliestStopEpochs = std::max({std::min(plateauEnd, cap), ceilDivide(rule.minSteps, stepsPerEpoch),
                                          status.epochs + 1});
  }
  return status;
}

bool runFinished(int fixedEpochs, int64_t epochsDone, const ConvergenceStatus& status) {
  return fixedEpochs > 0 ? epochsDone >= fixedEpochs : status.stop;
}

std::string runStopReason(int fixedEpochs, int64_t epochsDone, const ConvergenceStatus& status) {
  if (!runFinished(fixedEpochs, epochsDone, status)) return "";
  if (fixedEpochs > 0) return "finished the " + std::to_string(fixedEpochs) + " epochs asked for";
  return status.reason;
}

int64_t runEpochs(int fixedEpochs, const ConvergenceStatus& status) {
  return fixedEpochs > 0 ? fixedEpochs : status.earliestStopEpochs;
}

}  // namespace n3dmm
