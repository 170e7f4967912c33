#pragma once
// Turning a GAN training run into a .n3dmm model: the generator part alone (with the PCA baseline for
// comparison), or beside the autoencoder of an existing file that shares its template and hierarchy.
#include <string>
#include <utility>
#include <vector>

#include "model/data/dataset.h"
#include "model/format/checkpoint.h"
#include "model/training/gan_trainer.h"

namespace n3dmm {

// The mesh structure of a model file, for a GAN trained beside its autoencoder.
SharedStructure sharedStructureOf(const Checkpoint& checkpoint);

// beside (may be null): a checkpoint whose autoencoder, PCA, sample meshes and metadata are kept; its
// template, hierarchy, spirals and normalisation must be the ones the trainer used. Without it the
// checkpoint holds the generator, the given PCA and sampleCount evenly spaced test meshes. The metadata get
// gan_epochs, gan_best_epoch, gan_validation_nna (the best epoch's validation 1-NN accuracy) and
// gan_training_seconds (replaced when present), then extraMetadata (also replacing keys). bestEpoch: the
// generator of the best validation epoch, else the current one (gan_kept says which).
Checkpoint exportGenerator(GanTrainer& trainer, const Dataset& dataset, const Checkpoint* beside,
                           const PcaModel& pca, size_t sampleCount,
                           const std::vector<std::pair<std::string, std::string>>& extraMetadata,
                           bool bestEpoch = true);

}  // namespace n3dmm
