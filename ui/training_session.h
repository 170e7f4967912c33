#pragma once
// The explorer's side of a background training run: the Train panel's choices, the run itself, what it
// reported (progress, loss curves, test errors) and whether the viewer follows its snapshots. No ImGui and
// no GL: the panel draws from it, tests drive it directly. Everything here runs on the UI thread; the run's
// own thread lives inside BackgroundTrainer and is reached only through drain() once per frame.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/training/background_trainer.h"
#include "ui/explorer.h"
#include "ui/explorer_settings.h"

namespace n3dmm {

// What the Train panel edits. Plain values; TrainingSession::request() turns them into a TrainingRequest.
struct TrainingForm {
  bool generateDefaultDataset = true;  // the default synthetic heads (n3dmm synth's), made in memory
  std::string datasetFolder;           // otherwise: a dataset folder in any layout the loader reads
  ModelKind kind = ModelKind::Autoencoder;
  std::string preset = "simple";  // simple, large, dilated, coma (Chebyshev)
  int latentSize = 16;
  bool untilConvergence = true;  // run until the validation score stops improving; else exactly epochs
  int epochs = 100;
  int batchSize = 16;
  float learningRate = 1e-3f;
  int seed = 1;
  int saveEveryEpochs = 10;
  int threads = 0;  // the run's OpenMP threads; 0: all cores
  // GAN: store the generator beside the open model file's autoencoder, so the explorer can show it.
  bool besideOpenModel = true;
  std::string output;  // the model file; empty: a new file in defaultRunFolder()
};

// One point of a curve: x is the epoch as a real number (3.5: half-way through the fourth epoch).
struct CurvePoint {
  double x = 0;
  double y = 0;
};

// What the run reported, kept for the plots. Per-step series are thinned to at most kMaxStepPoints by
// keeping every other point whenever they fill up, so a run of any length costs the same to draw.
struct TrainingCurves {
  static constexpr size_t kMaxStepPoints = 2000;
  std::vector<CurvePoint> trainLoss;        // autoencoder: the epoch's running L1 loss; GAN: the estimate
  std::vector<CurvePoint> criticLoss;       // GAN
  std::vector<CurvePoint> generatorLoss;    // GAN
  std::vector<CurvePoint> validation;       // per epoch: the error (data units), or the GAN's 1-NN accuracy
  std::vector<CurvePoint> networkTestError; // per snapshot, data units
  std::vector<CurvePoint> pcaTestError;
  size_t stride = 1;                        // per-step points kept: one in `stride` steps
};

class TrainingSession {
 public:
  TrainingForm& form() { return form_; }
  const TrainingForm& form() const { return form_; }

  // The request the form describes, for the explorer's open model (a GAN beside it needs its file).
  // Throws std::invalid_argument naming the field.
  TrainingRequest request(const Explorer& explorer) const;
  // Starts a run of request(explorer); creates the output's folder. Throws std::invalid_argument for a bad
  // form and std::logic_error while a run is active. The curves and messages of the last run are cleared.
  void start(const Explorer& explorer);
  void pause() { trainer_.pause(); }
  void resume() { trainer_.resume(); }
  // Asks the run to stop; it saves and ends as Stopped (update() reports it).
  void stop() { trainer_.stop(); }
  // Blocks until the run's thread has ended (used when the window closes).
  void wait() { trainer_.wait(); }

  // Once per frame: drains the run, extends the curves, and when following hands a new snapshot's model to
  // the explorer (Explorer::updateModel, so the user's place stays). A run that saved and ended joins the
  // recent files.
  void update(Explorer& explorer, ExplorerSettings& settings);

  TrainerState state() const { return state_; }
  // A run that has started and not reached a final state.
  bool active() const { return started_ && !isFinal(state_); }
  bool started() const { return started_; }
  const std::string& message() const { return message_; }
  const TrainingRequest& runningRequest() const { return request_; }
  const std::optional<TrainingEvent>& latestEvent() const { return latest_; }
  const std::shared_ptr<const TrainingSnapshot>& latestSnapshot() const { return snapshot_; }
  const TrainingCurves& curves() const { return curves_; }
  int trainerThreads() const { return trainerThreads_; }
  // Fraction of the run's steps done, in [0, 1].
  double progressFraction() const;

  // Following: the viewer shows the run's latest snapshot (now, and each new one). Turning it off leaves
  // the last shown snapshot in place; the user can open any model meanwhile.
  bool following() const { return following_; }
  void setFollowing(bool follow, Explorer& explorer);
  // The saved file of a run that ended and saved (empty otherwise).
  const std::filesystem::path& finishedModel() const { return finished_; }

  // Where runs go by default: $N3DMM_RUNS_DIR, else $XDG_DATA_HOME/n3dmm/runs, else ~/.local/share/n3dmm/runs.
  static std::filesystem::path defaultRunFolder();

 private:
  void record(const TrainingEvent& event);
  void showSnapshot(Explorer& explorer);
  std::string snapshotName() const;

  TrainingForm form_;
  BackgroundTrainer trainer_;
  TrainingRequest request_;
  bool started_ = false;
  TrainerState state_ = TrainerState::Idle;
  std::string message_;
  std::optional<TrainingEvent> latest_;
  std::shared_ptr<const TrainingSnapshot> snapshot_;
  bool snapshotShown_ = false;
  TrainingCurves curves_;
  int trainerThreads_ = 0;
  bool following_ = true;
  bool saved_ = false;  // the run wrote its file at least once
  std::filesystem::path finished_;
};

}  // namespace n3dmm
