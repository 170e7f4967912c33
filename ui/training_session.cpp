#include "ui/training_session.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <stdexcept>

namespace n3dmm {
namespace {

std::string timestamp(const char* format) {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char text[64];
  std::strftime(text, sizeof text, format, &local);
  return text;
}

// Every other point, keeping the first and the newest: halves a series that filled up.
void thin(std::vector<CurvePoint>& points) {
  std::vector<CurvePoint> kept;
  kept.reserve(points.size() / 2 + 1);
  for (size_t i = 0; i < points.size(); i += 2) kept.push_back(points[i]);
  if (points.size() % 2 == 0 && !points.empty()) kept.back() = points.back();
  points.swap(kept);
}

}  // namespace

std::filesystem::path TrainingSession::defaultRunFolder() {
  if (const char* runs = std::getenv("N3DMM_RUNS_DIR"); runs && *runs) return runs;
  if (const char* data = std::getenv("XDG_DATA_HOME"); data && *data) {
    return std::filesystem::path(data) / "n3dmm" / "runs";
  }
  const char* home = std::getenv("HOME");
  return std::filesystem::path(home && *home ? home : ".") / ".local" / "share" / "n3dmm" / "runs";
}

TrainingRequest TrainingSession::request(const Explorer& explorer) const {
  TrainingRequest request;
  request.generateDefaultDataset = form_.generateDefaultDataset;
  if (!form_.generateDefaultDataset) {
    if (form_.datasetFolder.empty()) {
      throw std::invalid_argument("dataset: choose a dataset folder, or generate the default dataset");
    }
    request.dataset.directory = form_.datasetFolder;
  }
  request.kind = form_.kind;
  try {
    request.architecture = Architecture::fromPreset(form_.preset, form_.latentSize);
  } catch (const std::exception& error) {
    throw std::invalid_argument(std::string("architecture: ") + error.what());
  }
  request.epochs = form_.untilConvergence ? 0 : form_.epochs;
  request.batchSize = form_.batchSize;
  request.learningRate = form_.learningRate;
  if (form_.seed < 0) throw std::invalid_argument("seed: expected >= 0, got " + std::to_string(form_.seed));
  request.seed = static_cast<uint64_t>(form_.seed);
  request.saveEveryEpochs = form_.saveEveryEpochs;
  request.threads = form_.threads;
  const std::string kindName = form_.kind == ModelKind::Gan ? "gan" : "autoencoder";
  if (form_.kind == ModelKind::Gan && form_.besideOpenModel) {
    if (explorer.modelPath().empty()) {
      throw std::invalid_argument(
          "beside model: the GAN is stored beside the open model's autoencoder, but no model file is open "
          "(open one, or train the GAN alone)");
    }
    request.besideModel = explorer.modelPath();
  }
  request.output = form_.output.empty()
                       ? defaultRunFolder() / (kindName + "-" + timestamp("%Y%m%d-%H%M%S") + ".n3dmm")
                       : std::filesystem::path(form_.output);
  request.extraMetadata = {{"trained_by", "n3dmm-explorer (Train panel)"},
                           {"created", timestamp("%Y-%m-%dT%H:%M:%S")}};
  return request;
}

void TrainingSession::start(const Explorer& explorer) {
  if (active()) throw std::logic_error("a training run is still " + std::string(trainerStateName(state_)));
  TrainingRequest next = request(explorer);
  const std::filesystem::path folder = next.output.parent_path();
  if (!folder.empty()) {
    std::error_code error;
    std::filesystem::create_directories(folder, error);
    if (error) {
      throw std::invalid_argument("output: cannot create the folder '" + folder.string() + "': " + error.message());
    }
  }
  trainer_.start(next);
  request_ = std::move(next);
  started_ = true;
  state_ = TrainerState::Preparing;
  message_.clear();
  latest_.reset();
  snapshot_.reset();
  snapshotShown_ = false;
  curves_ = TrainingCurves{};
  trainerThreads_ = 0;
  saved_ = false;
  finished_.clear();
}

void TrainingSession::record(const TrainingEvent& event) {
  const TrainingProgress& progress = event.progress;
  const double steps = static_cast<double>(std::max<int64_t>(1, progress.stepsPerEpoch));
  const double x = progress.epoch + static_cast<double>(progress.stepInEpoch) / steps;
  if (progress.epochFinished) {
    if (progress.validationError >= 0) curves_.validation.push_back({progress.epoch + 1.0, progress.validationError});
    return;
  }
  if (event.globalStep % static_cast<int64_t>(curves_.stride) != 0) return;
  curves_.trainLoss.push_back({x, progress.trainLoss});
  if (request_.kind == ModelKind::Gan) {
    curves_.criticLoss.push_back({x, progress.criticLoss});
    if (progress.generatorLoss != 0) curves_.generatorLoss.push_back({x, progress.generatorLoss});
  }
  if (curves_.trainLoss.size() >= TrainingCurves::kMaxStepPoints) {
    thin(curves_.trainLoss);
    thin(curves_.criticLoss);
    thin(curves_.generatorLoss);
    curves_.stride *= 2;
  }
}

void TrainingSession::update(Explorer& explorer, ExplorerSettings& settings) {
  if (!started_) return;
  TrainerUpdate update = trainer_.drain();
  state_ = update.state;
  message_ = update.message;
  if (update.trainerThreads > 0) trainerThreads_ = update.trainerThreads;
  for (const TrainingEvent& event : update.events) record(event);
  if (!update.events.empty()) latest_ = update.events.back();
  if (update.snapshot) {
    snapshot_ = std::move(update.snapshot);
    snapshotShown_ = false;
    if (snapshot_->networkTestError >= 0) {
      const double epoch = static_cast<double>(snapshot_->epoch);
      curves_.networkTestError.push_back({epoch, snapshot_->networkTestError});
      if (snapshot_->pcaTestError >= 0) curves_.pcaTestError.push_back({epoch, snapshot_->pcaTestError});
    }
  }
  if (following_) showSnapshot(explorer);
  // The file is written (saved) before the run reports its final state, often in an earlier drain.
  saved_ = saved_ || update.saved;
  if (saved_ && finished_.empty() && (state_ == TrainerState::Finished || state_ == TrainerState::Stopped)) {
    finished_ = request_.output;
    settings.addRecentModel(request_.output);
  }
}

std::string TrainingSession::snapshotName() const {
  return "training: " + request_.output.filename().string() + ", epoch " + std::to_string(snapshot_->epoch) +
         (isFinal(state_) ? " (saved)" : "");
}

void TrainingSession::showSnapshot(Explorer& explorer) {
  if (!snapshot_ || snapshotShown_ || !snapshot_->model) return;
  // The run never touches a published snapshot again: the viewer may decode with its model.
  explorer.updateModel(snapshot_->model, snapshotName());
  snapshotShown_ = true;
}

void TrainingSession::setFollowing(bool follow, Explorer& explorer) {
  following_ = follow;
  if (follow) {
    snapshotShown_ = false;
    showSnapshot(explorer);
  }
}

double TrainingSession::progressFraction() const {
  if (!latest_) return 0;
  const TrainingProgress& progress = latest_->progress;
  const double total = static_cast<double>(progress.epochs) * static_cast<double>(progress.stepsPerEpoch);
  if (total <= 0) return 0;
  const double done = static_cast<double>(progress.epoch) * static_cast<double>(progress.stepsPerEpoch) +
                      static_cast<double>(progress.stepInEpoch);
  return std::min(1.0, std::max(0.0, done / total));
}

}  // namespace n3dmm
