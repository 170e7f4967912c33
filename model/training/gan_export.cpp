#include "model/training/gan_export.h"

#include <stdexcept>

namespace n3dmm {

SharedStructure sharedStructureOf(const Checkpoint& checkpoint) {
  SharedStructure structure;
  structure.hierarchy = checkpoint.hierarchy;
  structure.spirals = checkpoint.spirals;
  structure.normalisation = checkpoint.normalisation;
  return structure;
}

Checkpoint exportGenerator(GanTrainer& trainer, const Dataset& dataset, const Checkpoint* beside,
                           const PcaModel& pca, size_t sampleCount,
                           const std::vector<std::pair<std::string, std::string>>& extraMetadata,
                           bool bestEpoch) {
  Checkpoint checkpoint;
  if (beside) {
    if (beside->normalisation.mean != trainer.normalisation().mean ||
        beside->normalisation.std != trainer.normalisation().std ||
        beside->hierarchy.levels.size() != trainer.hierarchy().levels.size()) {
      throw std::runtime_error(
          "GAN export: the trainer did not use the normalisation and hierarchy of the file it "
          "is stored beside");
    }
    checkpoint = *beside;
  } else {
    checkpoint.templateMesh = dataset.templateMesh;
    checkpoint.hierarchy = trainer.hierarchy();
    checkpoint.spirals = trainer.spirals();
    checkpoint.normalisation = trainer.normalisation();
    checkpoint.pca = pca;
    checkpoint.metadata = {{"dataset", dataset.description}};
    checkpoint.sampleMeshes =
        evenlySpacedMeshes(dataset.test, sampleCount, dataset.vertexCount(), dataset.attributeNames.size());
    if (!checkpoint.sampleMeshes.attributes.empty()) checkpoint.sampleAttributeNames = dataset.attributeNames;
  }
  checkpoint.generator = trainer.generatorPart(bestEpoch);
  const TrainingState& training = checkpoint.generator->training;
  setMetadata(checkpoint.metadata, "gan_epochs", std::to_string(training.epoch));
  setMetadata(checkpoint.metadata, "gan_best_epoch", std::to_string(training.bestEpoch + 1));
  setMetadata(checkpoint.metadata, "gan_validation_nna", metadataNumber(training.bestValidationError));
  setMetadata(checkpoint.metadata, "gan_training_seconds", metadataNumber(training.secondsTrained));
  setMetadata(checkpoint.metadata, "gan_kept",
              bestEpoch ? "best epoch " + std::to_string(training.bestEpoch + 1)
                        : "last epoch " + std::to_string(training.epoch));
  for (const auto& [key, value] : extraMetadata) setMetadata(checkpoint.metadata, key, value);
  return checkpoint;
}

}  // namespace n3dmm
