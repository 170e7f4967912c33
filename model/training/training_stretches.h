#pragma once
// The one save-every loop of n3dmm train, train-gan, compare and the Train panel: a run trained in
// stretches of K epochs with a save between them, so that a crash loses at most K epochs.
#include <atomic>
#include <functional>

#include "model/training/autoencoder_trainer.h"  // TrainingOutcome, TrainingProgress

namespace n3dmm {

// Trains `trainer` (anything with run(cancel, onProgress, untilEpoch), finished() and schedule(), as
// AutoencoderTrainer and GanTrainer) until it is finished, cancelled or fails. After every stretch of
// saveEveryEpochs epochs that does not end the run, saveBetween() is called; 0 trains in one stretch.
// Returns how the last stretch ended. The final save is the caller's: it differs on each outcome.
template <typename Trainer>
TrainingOutcome trainInStretches(Trainer& trainer, int saveEveryEpochs, const std::atomic<bool>& cancel,
                                 const std::function<void(const TrainingProgress&)>& onProgress,
                                 const std::function<void()>& saveBetween) {
  TrainingOutcome outcome = TrainingOutcome::Finished;
  while (!trainer.finished()) {
    const int stretchEnd = saveEveryEpochs > 0 ? static_cast<int>(trainer.schedule().epoch) + saveEveryEpochs : -1;
    outcome = trainer.run(cancel, onProgress, stretchEnd);
    if (outcome != TrainingOutcome::Finished) break;
    if (!trainer.finished()) saveBetween();
  }
  return outcome;
}

}  // namespace n3dmm
