#pragma once
// One training run, from its options to its model file: what n3dmm train, n3dmm train-gan, n3dmm compare
// and the explorer's Train panel (BackgroundTrainer) share. The caller reads the dataset (and the file it
// resumes or joins) and says when to stop; a run owns the dataset, the trainer and the PCA baseline, trains
// in stretches of saveEveryEpochs epochs with a save between them, and builds and writes the model file.
// In a distributed run every rank trains; rank 0 alone keeps the PCA baseline and writes files.
#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/data/dataset.h"
#include "model/distributed/process_group.h"
#include "model/format/checkpoint.h"
#include "model/latent/latent_gan.h"
#include "model/training/autoencoder_trainer.h"
#include "model/training/gan_trainer.h"
#include "model/training/model_export.h"

namespace n3dmm {

using Metadata = std::vector<std::pair<std::string, std::string>>;

struct AutoencoderRunOptions {
  Architecture architecture = Architecture::fromPreset("simple", 16);  // a resumed run's own, when resuming
  TrainingOptions training;       // length, batch, learning rate, seed (a resumed run's own seed), orderings
  std::filesystem::path output;   // the model file, written atomically
  int saveEveryEpochs = 10;       // also save after every K epochs; 0: only at the end
  size_t sampleCount = 32;        // test meshes stored in the model file for the explorer
  // What save(true) trains on the training codes (steps 0: none); its seed becomes the run's.
  LatentGanOptions latentGan;
  Metadata metadata;              // the file's metadata beyond the exporter's (command line, units, ...)
};

class AutoencoderRun {
 public:
  // dataset: with its validation split already taken, shared with the caller (n3dmm compare trains every
  // row on one copy); the trainer reads it throughout. resumed: the saved schedule to continue (a file of
  // the same architecture and template). baseline: the PCA the file stores; none: fitted when first needed.
  // group: train data-parallel with its ranks (it must outlive the run); rank 0 fits a missing baseline
  // before joining them, so that they never wait for it in a step.
  AutoencoderRun(std::shared_ptr<const Dataset> dataset, AutoencoderRunOptions options,
                 const TrainingState* resumed = nullptr, std::optional<PcaModel> baseline = std::nullopt, ProcessGroup* group = nullptr);

  AutoencoderTrainer& trainer() { return *trainer_; }
  const Dataset& dataset() const { return *dataset_; }
  const AutoencoderRunOptions& options() const { return options_; }
  bool writesFiles() const { return rank_ == 0; }
  // The baseline (empty on ranks other than 0).
  const PcaModel& pca();

  // Trains until finished, stopped or failed; saveBetween() after every stretch that does not end the run.
  TrainingOutcome train(const std::atomic<bool>& stop, const std::function<void(const TrainingProgress&)>& onProgress,
                        const std::function<void()>& saveBetween);

  // The model file as it stands (best weights, resume state, statistics, test errors, the options' metadata
  // and, once finished, the stop reason) with its test evaluation.
  std::pair<Checkpoint, ModelEvaluation> modelFile();
  // Writes modelFile() to the output (rank 0; the others write nothing and return an empty result).
  // withLatentGan: with the options' latent GAN trained on the codes first; latentGanProgress as
  // trainLatentGan's (false stops it early, keeping the generator so far).
  struct Saved {
    ModelEvaluation evaluation;  // of the test split
    std::string latentGanSummary;  // latentGanText of the trained latent GAN; empty when none was trained
    LatentGanReport latentGanReport;
  };
  Saved save(bool withLatentGan = false, const std::function<bool(int, double)>& latentGanProgress = {});

 private:
  std::shared_ptr<const Dataset> dataset_;
  AutoencoderRunOptions options_;
  int rank_ = 0;
  std::unique_ptr<AutoencoderTrainer> trainer_;
  std::optional<PcaModel> pca_;
};

struct GanRunOptions {
  // Both networks'. Beside an autoencoder its levels are the autoencoder's (and with warmStart, all of it).
  Architecture architecture = Architecture::fromPreset("simple", 16);
  GanOptions training;
  std::filesystem::path output;
  int saveEveryEpochs = 5;
  size_t sampleCount = 32;   // test meshes stored in a file of the generator alone
  // The file's generator: the last epoch's, or the best validation epoch's. The last by default: on small
  // validation splits the best epoch is the noise's pick, and a GAN from scratch improves with training.
  bool keepBestEpoch = false;
  // Start the generator from the autoencoder's decoder and latent Gaussian of the file it joins.
  bool warmStart = false;
  Metadata metadata;
};

// The file a new GAN is stored beside: its autoencoder, PCA and samples stay, its generator goes. Throws
// std::runtime_error naming the file when it holds no autoencoder or its topology differs from the dataset's.
Checkpoint besideCheckpoint(const std::filesystem::path& path, const Dataset& dataset);
// Throws std::runtime_error naming `name` when the checkpoint's template is not the dataset's topology.
void requireSameTopology(const Checkpoint& checkpoint, const Dataset& dataset, const std::string& name);

class GanRun {
 public:
  // base: the file the generator joins (besideCheckpoint, or the resumed file itself), sharing its template,
  // hierarchy, spirals and normalisation; none: a file of the generator alone. resumed: the generator's saved
  // schedule to continue (its options replace the given training options). group as AutoencoderRun's.
  // Throws std::invalid_argument for a warm start without a base autoencoder.
  GanRun(std::shared_ptr<const Dataset> dataset, GanRunOptions options, std::optional<Checkpoint> base,
         const TrainingState* resumed = nullptr, ProcessGroup* group = nullptr);

  GanTrainer& trainer() { return *trainer_; }
  const Dataset& dataset() const { return *dataset_; }
  const GanRunOptions& options() const { return options_; }
  const Checkpoint* base() const { return base_ ? &*base_ : nullptr; }
  bool writesFiles() const { return rank_ == 0; }
  // The base file's baseline, else one fitted when first needed (empty on ranks other than 0).
  const PcaModel& pca();

  TrainingOutcome train(const std::atomic<bool>& stop, const std::function<void(const TrainingProgress&)>& onProgress,
                        const std::function<void()>& saveBetween);
  // The model file as it stands: the generator (best or last epoch's) with the base file's parts, the
  // options' metadata and, once finished, the stop reason.
  Checkpoint modelFile();
  void save();  // modelFile() to the output, by rank 0

 private:
  std::shared_ptr<const Dataset> dataset_;
  GanRunOptions options_;
  std::optional<Checkpoint> base_;
  int rank_ = 0;
  std::unique_ptr<GanTrainer> trainer_;
  std::optional<PcaModel> pca_;
};

}  // namespace n3dmm
