#include "model/training/training_runs.h"

#include <mutex>
#include <stdexcept>

#include "model/training/gan_export.h"
#include "model/training/training_stretches.h"

namespace n3dmm {
namespace {

// Both trainers seed torch's global generator and draw their initial weights from it while they are
// constructed: two runs constructing at once (the explorer's and a test's) would interleave their draws and
// lose reproducibility.
std::mutex& initialisationMutex() {
  static std::mutex mutex;
  return mutex;
}

// The architecture of a generator joining base: its levels and spirals are the file's autoencoder's.
Architecture architectureBeside(const Architecture& asked, const Checkpoint& base, bool warmStart) {
  const Architecture& structure = base.autoencoder->architecture;
  Architecture architecture = warmStart ? structure : asked;
  architecture.factors = structure.factors;
  architecture.hops = structure.hops;
  architecture.dilation = structure.dilation;
  architecture.validate();
  return architecture;
}

}  // namespace

AutoencoderRun::AutoencoderRun(std::shared_ptr<const Dataset> dataset, AutoencoderRunOptions options,
                               const TrainingState* resumed, std::optional<PcaModel> baseline,
                               ProcessGroup* group)
    : dataset_(std::move(dataset)), options_(std::move(options)), pca_(std::move(baseline)) {
  {
    const std::lock_guard<std::mutex> lock(initialisationMutex());
    trainer_ = std::make_unique<AutoencoderTrainer>(*dataset_, options_.architecture, options_.training);
  }
  if (resumed) trainer_->resumeFrom(*resumed);
  if (group) {
    rank_ = group->rank();
    pca();
    trainer_->distribute(*group);
  }
}

const PcaModel& AutoencoderRun::pca() {
  if (!pca_) {
    pca_ = writesFiles() ? fitPcaBaseline(*dataset_, trainer_->normalisation(), options_.architecture.latentSize)
                         : PcaModel{};
  }
  return *pca_;
}

TrainingOutcome AutoencoderRun::train(const std::atomic<bool>& stop,
                                      const std::function<void(const TrainingProgress&)>& onProgress,
                                      const std::function<void()>& saveBetween) {
  return trainInStretches(*trainer_, options_.saveEveryEpochs, stop, onProgress, saveBetween);
}

std::pair<Checkpoint, ModelEvaluation> AutoencoderRun::modelFile() {
  Metadata metadata = options_.metadata;
  if (trainer_->finished()) metadata.emplace_back("stop_reason", trainer_->stopReason());
  return exportModel(*trainer_, *dataset_, pca(), options_.sampleCount, metadata);
}

AutoencoderRun::Saved AutoencoderRun::save(bool withLatentGan,
                                           const std::function<bool(int, double)>& latentGanProgress) {
  Saved saved;
  if (!writesFiles()) return saved;
  auto [checkpoint, evaluation] = modelFile();
  saved.evaluation = evaluation;
  if (withLatentGan && options_.latentGan.steps > 0) {
    LatentGanOptions latentGan = options_.latentGan;
    latentGan.seed = options_.training.seed;
    saved.latentGanReport = addLatentGan(checkpoint, *dataset_, latentGan, latentGanProgress);
    saved.latentGanSummary = latentGanText(*checkpoint.autoencoder->latentGan, saved.latentGanReport);
  }
  saveCheckpoint(options_.output, checkpoint);
  return saved;
}

void requireSameTopology(const Checkpoint& checkpoint, const Dataset& dataset, const std::string& name) {
  if (checkpoint.templateMesh.vertexCount() != dataset.vertexCount() ||
      checkpoint.templateMesh.triangles != dataset.templateMesh.triangles) {
    throw std::runtime_error(name + ": its template differs from " + dataset.description +
                             "'s (not the same topology)");
  }
}

Checkpoint besideCheckpoint(const std::filesystem::path& path, const Dataset& dataset) {
  Checkpoint checkpoint = loadCheckpoint(path);
  if (!checkpoint.autoencoder) {
    throw std::runtime_error(path.string() + ": holds no autoencoder to store the generator beside");
  }
  requireSameTopology(checkpoint, dataset, path.string());
  checkpoint.generator.reset();
  return checkpoint;
}

GanRun::GanRun(std::shared_ptr<const Dataset> dataset, GanRunOptions options, std::optional<Checkpoint> base,
               const TrainingState* resumed, ProcessGroup* group)
    : dataset_(std::move(dataset)), options_(std::move(options)), base_(std::move(base)) {
  if (options_.warmStart && !(base_ && base_->autoencoder)) {
    throw std::invalid_argument("GAN run: a warm start needs a file with an autoencoder to start from");
  }
  if (base_ && base_->autoencoder && !resumed) {
    options_.architecture = architectureBeside(options_.architecture, *base_, options_.warmStart);
  }
  const std::optional<SharedStructure> shared =
      base_ ? std::optional(sharedStructureOf(*base_)) : std::nullopt;
  {
    const std::lock_guard<std::mutex> lock(initialisationMutex());
    trainer_ = std::make_unique<GanTrainer>(*dataset_, options_.architecture, options_.training,
                                            shared ? &*shared : nullptr);
  }
  if (options_.warmStart) trainer_->initialiseGenerator(*base_->autoencoder);
  if (resumed) {
    trainer_->resumeFrom(*resumed);
    options_.training = trainer_->options();
  }
  if (group) {
    rank_ = group->rank();
    pca();
    trainer_->distribute(*group);
  }
}

const PcaModel& GanRun::pca() {
  if (!pca_) {
    pca_ = !writesFiles()          ? PcaModel{}
           : base_ && base_->pca ? *base_->pca
                                 : fitPcaBaseline(*dataset_, trainer_->normalisation(),
                                                  options_.architecture.latentSize);
  }
  return *pca_;
}

TrainingOutcome GanRun::train(const std::atomic<bool>& stop,
                              const std::function<void(const TrainingProgress&)>& onProgress,
                              const std::function<void()>& saveBetween) {
  return trainInStretches(*trainer_, options_.saveEveryEpochs, stop, onProgress, saveBetween);
}

Checkpoint GanRun::modelFile() {
  Metadata metadata = options_.metadata;
  if (trainer_->finished()) metadata.emplace_back("gan_stop_reason", trainer_->stopReason());
  return exportGenerator(*trainer_, *dataset_, base(), pca(), options_.sampleCount, metadata,
                         options_.keepBestEpoch);
}

void GanRun::save() {
  if (writesFiles()) saveCheckpoint(options_.output, modelFile());
}

}  // namespace n3dmm
