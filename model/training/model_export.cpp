#include "model/training/model_export.h"

#include "model/geometry/surface_roughness.h"
#include "model/inference/morphable_model.h"
#include "model/latent/semantic_directions.h"

namespace n3dmm {

ModelEvaluation evaluateModel(const Checkpoint& checkpoint, const MeshSet& meshes) {
  MorphableModel model(checkpoint);
  const size_t v = model.vertexCount();
  ModelEvaluation evaluation;
  const std::vector<float> codes = model.encode(meshes.positions.data(), meshes.count);
  const std::vector<float> network = model.decode(codes.data(), meshes.count);
  evaluation.network = reconstructionErrors(meshes.positions.data(), network.data(), meshes.count, v);
  const SurfaceRoughness roughness(checkpoint.templateMesh);
  evaluation.truthRoughness = roughness.meanOf(meshes.positions.data(), meshes.count);
  evaluation.networkRoughness = roughness.meanOf(network.data(), meshes.count);
  if (checkpoint.pca) {
    const std::vector<float> pcaCodes = model.pcaEncode(meshes.positions.data(), meshes.count);
    const std::vector<float> pca = model.pcaDecode(pcaCodes.data(), meshes.count);
    evaluation.pca = reconstructionErrors(meshes.positions.data(), pca.data(), meshes.count, v);
    evaluation.pcaRoughness = roughness.meanOf(pca.data(), meshes.count);
  }
  return evaluation;
}

void addTrainingDataStatistics(Checkpoint& checkpoint, const Dataset& dataset, size_t sampleCount) {
  const int d = checkpoint.autoencoder->architecture.latentSize;
  // Latent statistics of the training codes: the sliders' sigma units and the Gaussian for sampling.
  MorphableModel model(checkpoint);
  const std::vector<float> codes = model.encode(dataset.train.positions.data(), dataset.train.count);
  const torch::Tensor z = torch::from_blob(const_cast<float*>(codes.data()),
                                           {static_cast<int64_t>(dataset.train.count), d})
                              .to(torch::kFloat64);
  const torch::Tensor mean = z.mean(0);
  const torch::Tensor centred = z - mean;
  const double denominator = std::max<double>(1.0, static_cast<double>(dataset.train.count) - 1.0);
  checkpoint.autoencoder->latentStatistics.mean = mean;
  checkpoint.autoencoder->latentStatistics.covariance = torch::matmul(centred.t(), centred) / denominator;
  // A mixture of Gaussians on the same codes, its size chosen by the validation codes' likelihood.
  std::vector<float> validationCodes;
  torch::Tensor validation;  // none: the size is chosen by BIC on the training codes
  if (dataset.validation.count > 0) {
    validationCodes = model.encode(dataset.validation.positions.data(), dataset.validation.count);
    validation = torch::from_blob(validationCodes.data(), {static_cast<int64_t>(dataset.validation.count), d});
  }
  const MixtureChoice mixture = chooseGaussianMixture(z, validation);
  checkpoint.autoencoder->latentMixture = mixture.mixture;
  setMetadata(checkpoint.metadata, "latent_mixture", mixtureChoiceText(mixture));
  // The same codes give the named sliders, when the data records what generated each mesh.
  const MeshSet& train = dataset.train;
  if (!dataset.attributeNames.empty() && train.count >= 2 &&
      train.attributes.size() == train.count * dataset.attributeNames.size()) {
    checkpoint.autoencoder->semanticDirections = fitSemanticDirections(
        codes.data(), train.count, d, train.attributes.data(), dataset.attributeNames);
  }
  checkpoint.sampleMeshes =
      evenlySpacedMeshes(dataset.test, sampleCount, dataset.vertexCount(), dataset.attributeNames.size());
  if (!checkpoint.sampleMeshes.attributes.empty()) checkpoint.sampleAttributeNames = dataset.attributeNames;
}

LatentGanReport addLatentGan(Checkpoint& checkpoint, const Dataset& dataset, const LatentGanOptions& options,
                             const std::function<bool(int, double)>& progress) {
  const int d = checkpoint.autoencoder->architecture.latentSize;
  MorphableModel model(checkpoint);
  std::vector<float> codes = model.encode(dataset.train.positions.data(), dataset.train.count);
  const torch::Tensor z = torch::from_blob(codes.data(), {static_cast<int64_t>(dataset.train.count), d});
  LatentGanReport report;
  checkpoint.autoencoder->latentGan = trainLatentGan(z, options, progress, &report);
  setMetadata(checkpoint.metadata, "latent_gan", latentGanText(*checkpoint.autoencoder->latentGan, report));
  return report;
}

std::pair<Checkpoint, ModelEvaluation> exportModel(AutoencoderTrainer& trainer, const Dataset& dataset,
                                                   const PcaModel& pca, size_t sampleCount,
                                                   const std::vector<std::pair<std::string, std::string>>& extraMetadata) {
  Checkpoint checkpoint;
  checkpoint.templateMesh = dataset.templateMesh;
  checkpoint.hierarchy = trainer.hierarchy();
  checkpoint.spirals = trainer.spirals();
  checkpoint.normalisation = trainer.normalisation();
  AutoencoderPart part;
  part.architecture = trainer.architecture();
  part.weights = trainer.bestOrCurrentWeights();
  part.training = trainer.trainingState();
  const int d = part.architecture.latentSize;
  part.latentStatistics.mean = torch::zeros({d}, torch::kFloat64);
  part.latentStatistics.covariance = torch::eye(d, torch::kFloat64);
  checkpoint.autoencoder = part;
  checkpoint.pca = pca;

  addTrainingDataStatistics(checkpoint, dataset, sampleCount);

  const ModelEvaluation evaluation = evaluateModel(checkpoint, dataset.test);
  const std::vector<std::pair<std::string, std::string>> statistics = checkpoint.metadata;
  checkpoint.metadata = {
      {"dataset", dataset.description},
      {"epochs", std::to_string(part.training.epoch)},
      {"best_epoch", std::to_string(part.training.bestEpoch + 1)},
      {"validation_error", metadataNumber(part.training.bestValidationError)},
      {"test_error_network", metadataNumber(evaluation.network.mean)},
      {"test_error_pca", metadataNumber(evaluation.pca.mean)},
      {"training_seconds", metadataNumber(part.training.secondsTrained)},
  };
  for (const auto& entry : statistics) checkpoint.metadata.push_back(entry);
  for (const auto& entry : extraMetadata) checkpoint.metadata.push_back(entry);
  return {std::move(checkpoint), evaluation};
}

PcaModel fitPcaBaseline(const Dataset& dataset, const Normalisation& normalisation, int components) {
  std::vector<float> normalised = dataset.train.positions;
  normalisation.normalise(normalised.data(), dataset.train.count);
  const torch::Tensor x = torch::from_blob(normalised.data(), {static_cast<int64_t>(dataset.train.count),
                                                               static_cast<int64_t>(dataset.vertexCount() * 3)});
  const int64_t usable = std::min<int64_t>(components, std::max<int64_t>(1, x.size(0) - 1));
  return PcaModel::fit(x, usable);
}

}  // namespace n3dmm
