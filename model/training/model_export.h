#pragma once
// Turning a training run into a self-contained .n3dmm model: best weights, latent statistics of the
// training set, the PCA baseline, test errors of both, and a handful of test meshes to show.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "model/data/dataset.h"
#include "model/training/autoencoder_trainer.h"
#include "model/format/checkpoint.h"
#include "model/latent/latent_gan.h"
#include "model/metrics/reconstruction_error.h"

namespace n3dmm {

struct ModelEvaluation {
  ReconstructionErrors network;  // on the test split, data units
  ReconstructionErrors pca;
  // Mean uniform-Laplacian length (surface_roughness.h) of the meshes and of their reconstructions.
  double truthRoughness = 0;
  double networkRoughness = 0;
  double pcaRoughness = 0;
};

// The PCA baseline with `components` components, fitted on the normalised training meshes.
PcaModel fitPcaBaseline(const Dataset& dataset, const Normalisation& normalisation, int components);

// Network and PCA reconstructions of meshes, with their errors against them.
ModelEvaluation evaluateModel(const Checkpoint& checkpoint, const MeshSet& meshes);

// What a model file learns from its data besides the weights: the latent mean and covariance of the
// training codes (the sliders' units, the sampling Gaussian), the semantic directions of the data's
// attributes, and sampleCount evenly spaced test meshes. The checkpoint must hold an autoencoder.
void addTrainingDataStatistics(Checkpoint& checkpoint, const Dataset& dataset, size_t sampleCount);

// Trains a latent GAN (latent_gan.h) on the codes of the training split and adds it to the checkpoint's
// autoencoder, with a "latent_gan" metadata line. progress as trainLatentGan's; returns its report.
LatentGanReport addLatentGan(Checkpoint& checkpoint, const Dataset& dataset, const LatentGanOptions& options,
                             const std::function<bool(int, double)>& progress = {});

// Builds the checkpoint of a run: the best weights so far (the current ones before the first validation),
// the trainer's resume state, latent mean and covariance of the training codes, the given PCA, test errors
// in the metadata (plus extraMetadata) and sampleCount evenly spaced test meshes. Returns the test errors.
std::pair<Checkpoint, ModelEvaluation> exportModel(AutoencoderTrainer& trainer, const Dataset& dataset,
                                                   const PcaModel& pca, size_t sampleCount,
                                                   const std::vector<std::pair<std::string, std::string>>& extraMetadata);

}  // namespace n3dmm
