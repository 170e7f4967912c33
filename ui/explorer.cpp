#include "ui/explorer.h"

#include <stdexcept>

namespace n3dmm {
namespace {

LatentGaussian gaussianOf(const MorphableModel& model) {
  return LatentGaussian::fromStatistics(model.checkpoint().autoencoder->latentStatistics);
}

std::shared_ptr<MeshGenerator> generatorOf(const MorphableModel& model) {
  return model.checkpoint().generator ? std::make_shared<MeshGenerator>(model.checkpoint()) : nullptr;
}

}  // namespace

void Explorer::openModel(const std::filesystem::path& path) {
  // Everything that can fail happens before the current model is touched.
  auto model = std::make_shared<MorphableModel>(MorphableModel::load(path));
  setModel(std::move(model), path.filename().string());
  loaded_.path = path;
}

void Explorer::setModel(std::shared_ptr<MorphableModel> model, const std::string& displayName) {
  if (!model) throw std::invalid_argument("Explorer::setModel: no model");
  LatentGaussian gaussian = gaussianOf(*model);
  std::shared_ptr<MeshGenerator> generator = generatorOf(*model);
  const Dataset* dataset = samples_.dataset();
  const bool keepDataset = dataset && dataset->templateMesh.vertexCount() == model->vertexCount() &&
                           dataset->templateMesh.triangles == model->checkpoint().templateMesh.triangles;
  loaded_ = LoadedModel{std::move(model), displayName, {}};
  if (!keepDataset) samples_.closeDataset();
  latent_.reset(std::move(gaussian));
  samples_.clearSelection();
  samples_.clearGenerated();
  operations_.setGenerator(std::move(generator));
  operations_.forgetChoices();
  viewSet_.measuresChanged();
  viewSet_.hover().reset();
  semantic_.refit(loaded_.model.get(), samples_.dataset());
}

void Explorer::updateModel(std::shared_ptr<MorphableModel> model, const std::string& displayName) {
  if (!model) throw std::invalid_argument("Explorer::updateModel: no model");
  const MorphableModel* shown = loaded_.model.get();
  const bool sameShape = shown && model->latentSize() == shown->latentSize() &&
                         model->vertexCount() == shown->vertexCount() &&
                         model->checkpoint().templateMesh.triangles == shown->checkpoint().templateMesh.triangles;
  if (!sameShape) {
    setModel(std::move(model), displayName);
    return;
  }
  LatentGaussian gaussian = gaussianOf(*model);
  std::shared_ptr<MeshGenerator> generator = generatorOf(*model);
  loaded_ = LoadedModel{std::move(model), displayName, {}};
  latent_.keepSlidersUnder(std::move(gaussian));
  operations_.setGenerator(std::move(generator));
  viewSet_.measuresChanged();
  viewSet_.hover().reset();
  semantic_.refit(loaded_.model.get(), samples_.dataset());
  samples_.encodeSelectionAgain();
  // Earlier codes belong to the earlier weights.
  latent_.restartHistory();
}

void Explorer::openDataset(const DatasetSource& source) {
  if (!hasModel()) throw std::runtime_error("open a model before a dataset");
  adoptDataset(loadDataset(source),
               source.directory.empty() ? source.trainNpy.parent_path().string() : source.directory.string());
}

void Explorer::adoptDataset(Dataset dataset, const std::string& name) {
  samples_.adoptDataset(std::move(dataset), name);
  viewSet_.measuresChanged();
  semantic_.refit(loaded_.model.get(), samples_.dataset());
}

}  // namespace n3dmm
