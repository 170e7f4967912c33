#include "app/cli/training_length.h"

#include "app/cli/arguments.h"

namespace n3dmm::cli {
std::string TrainingLength::description() const {
  if (epochs > 0) return std::to_string(epochs) + " epochs";
  return "until convergence (at least " + std::to_string(rule.minSteps) + " steps, at most " +
         std::to_string(rule.maxSteps) + "; patience " + std::to_string(rule.patienceSteps) + " steps, " +
         std::to_string(rule.maxReductions) + " learning-rate reductions)";
}

std::pair<std::string, std::string> TrainingLength::metadata(const std::string& key) const {
  return {key, epochs > 0 ? "epochs=" + std::to_string(epochs) : rule.text()};
}

std::vector<OptionSpec> trainingLengthOptionSpecs(const ConvergenceRule& defaultRule, const std::string& epochUnit) {
  return {
      {"epochs", "E|auto",
       "epochs in total, " + epochUnit + " (with --resume: the new total); auto: until the validation score stops "
       "improving",
       "auto"},
      {"min-steps", "N", "auto: train at least this many steps", std::to_string(defaultRule.minSteps)},
      {"max-steps", "N", "auto: stop after this many steps at the latest", std::to_string(defaultRule.maxSteps)},
      {"patience", "STEPS",
       "auto: steps (and at least " + std::to_string(defaultRule.patienceEpochs) +
           " epochs) without improvement that make a plateau",
       std::to_string(defaultRule.patienceSteps)},
  };
}

TrainingLength trainingLengthFrom(const Arguments& arguments, const ConvergenceRule& defaultRule,
                                  const std::vector<std::pair<std::string, std::string>>* resumedMetadata,
                                  const std::string& key) {
  TrainingLength length;
  length.rule = defaultRule;
  if (resumedMetadata) {
    for (const auto& [name, value] : *resumedMetadata) {
      if (name != key) continue;
      if (value.rfind("epochs=", 0) == 0) {
        length.epochs = std::stoi(value.substr(7));
      } else {
        length.rule = ConvergenceRule::fromText(value);
      }
    }
  }
  if (arguments.has("epochs")) {
    const std::string epochs = arguments.text("epochs");
    length.epochs = epochs == "auto" ? 0 : static_cast<int>(arguments.integer("epochs", 1, 1000000));
  }
  if (arguments.has("min-steps")) length.rule.minSteps = arguments.integer("min-steps", 0, 1LL << 40);
  if (arguments.has("max-steps")) length.rule.maxSteps = arguments.integer("max-steps", 1, 1LL << 40);
  if (arguments.has("patience")) length.rule.patienceSteps = arguments.integer("patience", 0, 1LL << 40);
  if (length.rule.maxSteps < length.rule.minSteps) {
    throw arguments.refusal("--max-steps: expected at least --min-steps (" + std::to_string(length.rule.minSteps) +
                            "), got " + std::to_string(length.rule.maxSteps));
  }
  length.rule.validate();
  return length;
}

Checkpoint fileToResume(const std::filesystem::path& out) {
  if (!std::filesystem::exists(out)) throw std::runtime_error(out.string() + ": nothing to resume (no such file)");
  return loadCheckpoint(out);
}

}  // namespace n3dmm::cli
