#pragma once
// How long a training run goes when no epoch count is given: until the validation score stops improving.
// A plateau (no real improvement for a patience window) reduces the learning rate; the plateau after the
// last reduction ends the run. A floor of steps keeps a small dataset from stopping after a few hundred
// steps, a cap stops a huge one. The score is the mean validation of the epochs of the last smoothingSteps
// steps, so that the noise of a small validation split (a handful of meshes validated every few steps)
// does not pass for progress. The decisions depend only on the per-epoch validations, so a resumed run
// replays them from its history and continues exactly.
#include <cstdint>
#include <string>
#include <vector>

namespace n3dmm {

struct ConvergenceRule {
  int64_t minSteps = 20000;      // never stop before this many steps
  int64_t maxSteps = 500000;     // stop here at the latest
  int64_t smoothingSteps = 250;  // the score averages the validations of this many steps (at least one epoch)
  int patienceEpochs = 5;        // a plateau lasts at least this many epochs
  int64_t patienceSteps = 4000;  // and at least this many steps
  double minImprovement = 0.002; // an epoch improves when its score is below best * (1 - minImprovement)
  double reductionFactor = 0.5;  // the learning rate is multiplied by this on a plateau
  int maxReductions = 3;

  // Throws std::invalid_argument naming the field and the expectation.
  void validate() const;
  // "min_steps=20000 max_steps=500000 ..." (kept in the model file so that --resume applies the same rule),
  // and back; fromText throws std::invalid_argument naming the bad key or value.
  std::string text() const;
  static ConvergenceRule fromText(const std::string& text);
  // The patience window and the smoothing window in epochs, for epochs of stepsPerEpoch steps.
  int64_t patienceWindow(int64_t stepsPerEpoch) const;
  int64_t smoothingWindow(int64_t stepsPerEpoch) const;
};

struct ConvergenceStatus {
  int64_t epochs = 0;           // epochs assessed
  double best = -1;             // the best (smoothed) score so far (< 0 before the first)
  int64_t bestEpoch = -1;       // the last epoch that improved (0-based)
  int reductions = 0;           // learning-rate reductions so far
  bool reducedAtLastEpoch = false;
  bool stop = false;
  std::string reason;           // why the run stopped, when it did
  int64_t earliestStopEpochs = 0;  // the run's length in epochs if no epoch improves from now on
};

// Replays the rule over the per-epoch validations (lower is better) of a run with stepsPerEpoch steps an
// epoch.
ConvergenceStatus assessConvergence(const ConvergenceRule& rule, const std::vector<double>& scores,
                                    int64_t stepsPerEpoch);

// A run's length: fixedEpochs > 0 epochs, or (fixedEpochs 0) until status says stop.
bool runFinished(int fixedEpochs, int64_t epochsDone, const ConvergenceStatus& status);
// Why a finished run ended; empty while it goes on.
std::string runStopReason(int fixedEpochs, int64_t epochsDone, const ConvergenceStatus& status);
// The run's length in epochs: fixedEpochs, or the earliest end under the rule.
int64_t runEpochs(int fixedEpochs, const ConvergenceStatus& status);

}  // namespace n3dmm
