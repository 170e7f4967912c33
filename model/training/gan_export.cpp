#include "model/training/gan_export.h"

#include <cstdio>
#include <stdexcept>

namespace n3dmm {
namespace {

std::string formatted(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6f", value);
  return text;
}

void setMetadata(std::vector<std::pair<std::string, std::string>>& metadata, const std::string& key,
                 const std::string& value) {
  for (auto& entry : metadata) {
    if (entry.first == key) {
      entry.second = value;
      return;
    }
  }
  metadata.emplace_back(key, value);
}

MeshSet evenlySpacedSamples(const MeshSet& from, size_t wanted, size_t vertexCount, size_t attributeCount) {
  MeshSet samples;
  const size_t count = std::min(wanted, from.count);
  for (size_t k = 0; k < count; ++k) {
    const size_t index = k * from.count / count;
    const float* mesh = from.mesh(index, vertexCount);
    samples.positions.insert(samples.positions.end(), mesh, mesh + vertexCount * 3);
    samples.labels.push_back(from.labels[index]);
    if (attributeCount > 0 && !from.attributes.empty()) {
      const auto begin = from.attributes.begin() + static_cast<std::ptrdiff_t>(index * attributeCount);
      samples.attributes.insert(samples.attributes.end(), begin,
                                begin + static_cast<std::ptrdiff_t>(attributeCount));
    }
  }
  samples.count = count;
  return samples;
}

}  // namespace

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
        evenlySpacedSamples(dataset.test, sampleCount, dataset.vertexCount(), dataset.attributeNames.size());
    if (!checkpoint.sampleMeshes.attributes.empty()) checkpoint.sampleAttributeNames = dataset.attributeNames;
  }
  checkpoint.generator = trainer.generatorPart(bestEpoch);
  const TrainingState& training = checkpoint.generator->training;
  setMetadata(checkpoint.metadata, "gan_epochs", std::to_string(training.epoch));
  setMetadata(checkpoint.metadata, "gan_best_epoch", std::to_string(training.bestEpoch + 1));
  setMetadata(checkpoint.metadata, "gan_validation_nna", formatted(training.bestValidationError));
  setMetadata(checkpoint.metadata, "gan_training_seconds", formatted(training.secondsTrained));
  setMetadata(checkpoint.metadata, "gan_kept",
              bestEpoch ? "best epoch " + std::to_string(training.bestEpoch + 1)
                        : "last epoch " + std::to_string(training.epoch));
  for (const auto& [key, value] : extraMetadata) setMetadata(checkpoint.metadata, key, value);
  return checkpoint;
}

}  // namespace n3dmm
