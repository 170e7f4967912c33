#pragma once
// Training progress on the terminal: a redrawn bar on a TTY, one plain line per epoch otherwise.
#include <chrono>
#include <cstdio>
#include <string>

#include "model/training/autoencoder_trainer.h"

namespace n3dmm::cli {

class ProgressBar {
 public:
  explicit ProgressBar(std::FILE* stream);
  void update(const TrainingProgress& progress);
  void finish();  // ends a partly drawn bar line
  void note(const std::string& line);  // a line of its own between bars, flushed at once

 private:
  std::FILE* stream_;
  bool terminal_;
  bool lineOpen_ = false;
  std::chrono::steady_clock::time_point lastDraw_{};
};

}  // namespace n3dmm::cli
