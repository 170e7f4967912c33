#pragma once
// The options that say how long `n3dmm train` and `n3dmm train-gan` run: a fixed number of epochs, or
// (the default) until the validation score stops improving, with a floor and a cap on the steps; and the
// file --resume continues, whose length a resumed run keeps.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "model/format/checkpoint.h"
#include "model/training/convergence.h"

namespace n3dmm::cli {

class Arguments;
struct OptionSpec;

inline const std::string kAutoencoderLengthKey = "training_length";
inline const std::string kGanLengthKey = "gan_training_length";

struct TrainingLength {
  int epochs = 0;  // > 0: fixed; 0: until convergence
  ConvergenceRule rule;

  // "100 epochs" or "until convergence (at least 20,000 steps, at most 500,000 or 300 epochs, ...)".
  std::string description() const;
  // What the model file keeps so that --resume runs the same way: key = "epochs=100" or the rule's text
  // (key: kAutoencoderLengthKey or kGanLengthKey, as one file can hold both runs).
  std::pair<std::string, std::string> metadata(const std::string& key) const;
};

// --epochs, --min-steps, --max-steps, --patience; defaultRule gives the defaults shown in --help.
std::vector<OptionSpec> trainingLengthOptionSpecs(const ConvergenceRule& defaultRule, const std::string& epochUnit);
// The length the options ask for. On --resume, options not given keep the resumed run's (from its model
// file's metadata, which may be empty for files of older versions: then the defaults apply).
TrainingLength trainingLengthFrom(const Arguments& arguments, const ConvergenceRule& defaultRule,
                                  const std::vector<std::pair<std::string, std::string>>* resumedMetadata,
                                  const std::string& key);

// The model file --resume continues; std::runtime_error when there is none.
Checkpoint fileToResume(const std::filesystem::path& out);

}  // namespace n3dmm::cli
