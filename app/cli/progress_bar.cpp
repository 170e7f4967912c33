#include "app/cli/progress_bar.h"

#include <unistd.h>

#include <string>

#include "model/core/duration_text.h"

namespace n3dmm::cli {

ProgressBar::ProgressBar(std::FILE* stream) : stream_(stream), terminal_(::isatty(::fileno(stream)) != 0) {}

void ProgressBar::update(const TrainingProgress& p) {
  char validation[32] = "-";
  if (p.validationError >= 0) std::snprintf(validation, sizeof validation, "%.4f", p.validationError);
  if (!terminal_) {
    if (!p.epochFinished) return;
    std::fprintf(stream_, "epoch %d/%s%d  loss %.5f  validation %s  %.0f meshes/s  eta %s\n", p.epoch + 1,
                 p.epochsEstimated ? ">=" : "", p.epochs, p.trainLoss, validation, p.meshesPerSecond,
                 durationText(p.etaSeconds).c_str());
    std::fflush(stream_);
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (!p.epochFinished && now - lastDraw_ < std::chrono::milliseconds(100)) return;
  lastDraw_ = now;
  constexpr int kWidth = 24;
  const double fraction =
      p.stepsPerEpoch > 0 ? static_cast<double>(p.stepInEpoch) / static_cast<double>(p.stepsPerEpoch) : 0;
  const int filled = static_cast<int>(fraction * kWidth);
  const std::string bar =
      std::string(static_cast<size_t>(filled), '#') + std::string(static_cast<size_t>(kWidth - filled), '.');
  std::fprintf(stream_,
               "\r\033[Kepoch %d/%s%d [%s] step %lld/%lld  loss %.5f  validation %s  %.0f meshes/s  eta %s",
               p.epoch + 1, p.epochsEstimated ? ">=" : "", p.epochs, bar.c_str(),
               static_cast<long long>(p.stepInEpoch), static_cast<long long>(p.stepsPerEpoch), p.trainLoss,
               validation, p.meshesPerSecond, durationText(p.etaSeconds).c_str());
  lineOpen_ = true;
  if (p.epochFinished) {
    std::fprintf(stream_, "\n");
    lineOpen_ = false;
  }
  std::fflush(stream_);
}

void ProgressBar::note(const std::string& line) {
  if (lineOpen_) std::fprintf(stream_, "\n");
  lineOpen_ = false;
  std::fprintf(stream_, "%s\n", line.c_str());
  std::fflush(stream_);
}

void ProgressBar::finish() {
  if (lineOpen_) std::fprintf(stream_, "\n");
  lineOpen_ = false;
  std::fflush(stream_);
}

}  // namespace n3dmm::cli
