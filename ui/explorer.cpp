#include "ui/explorer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "model/io/export_mesh.h"
#include "model/io/gltf_export.h"
#include "model/io/latent_walk.h"
#include "model/inference/model_sampling.h"
#include "model/latent/latent_mixture.h"
#include "model/metrics/reconstruction_error.h"

namespace n3dmm {
namespace {

constexpr size_t kBatch = 64;
// Semantic directions need clearly more codes than unknowns (one per attribute plus the intercept).
constexpr size_t kSemanticFitMeshes = 2000;

// A dataset's description with each path cut to its last part: the folders are those of the machine the
// model was trained on, which mean nothing here ("folder /home/a/faces (...)" -> "folder faces (...)").
std::string withoutFolders(const std::string& text) {
  std::string result;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(' ', start), text.size());
    std::string word = text.substr(start, end - start);
    while (word.size() > 1 && word.back() == '/') word.pop_back();
    if (const size_t slash = word.rfind('/'); slash != std::string::npos && word.size() > 1) word.erase(0, slash + 1);
    result += (start ? " " : "") + word;
    start = end + 1;
  }
  return result;
}

std::vector<float> perVertexErrors(const float* truth, const float* reconstruction, size_t vertexCount) {
  std::vector<float> errors(vertexCount);
  for (size_t v = 0; v < vertexCount; ++v) {
    const float dx = truth[3 * v] - reconstruction[3 * v];
    const float dy = truth[3 * v + 1] - reconstruction[3 * v + 1];
    const float dz = truth[3 * v + 2] - reconstruction[3 * v + 2];
    errors[v] = std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  return errors;
}

}  // namespace

const char* splitName(SampleSplit split) {
  switch (split) {
    case SampleSplit::Bundled: return "bundled";
    case SampleSplit::Train: return "train";
    case SampleSplit::Test: return "test";
    case SampleSplit::Generated: return "generated";
  }
  return "?";
}

SampleRef parseSampleRef(const std::string& text) {
  const size_t colon = text.find(':');
  const std::string split = text.substr(0, colon);
  const std::string index = colon == std::string::npos ? std::string() : text.substr(colon + 1);
  SampleRef sample;
  if (split == "test") {
    sample.split = SampleSplit::Test;
  } else if (split == "train") {
    sample.split = SampleSplit::Train;
  } else if (split == "bundled" || split == "sample") {
    sample.split = SampleSplit::Bundled;
  } else if (split == "generated") {
    sample.split = SampleSplit::Generated;
  } else {
    throw std::runtime_error("sample '" + text + "': expected split:index with split test, train, bundled or generated");
  }
  if (index.empty() || index.size() > 9 || index.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("sample '" + text + "': expected a non-negative index after ':'");
  }
  sample.index = std::stoul(index);
  return sample;
}

std::string formatSampleRef(const SampleRef& sample) {
  return std::string(splitName(sample.split)) + ":" + std::to_string(sample.index);
}

const char* viewModeName(ViewMode mode) {
  switch (mode) {
    case ViewMode::Shaded: return "shaded";
    case ViewMode::Heatmap: return "heatmap";
    case ViewMode::SideBySide: return "side-by-side";
  }
  return "?";
}

ViewMode parseViewMode(const std::string& text) {
  for (ViewMode mode : {ViewMode::Shaded, ViewMode::Heatmap, ViewMode::SideBySide}) {
    if (text == viewModeName(mode)) return mode;
  }
  throw std::runtime_error("view '" + text + "': expected shaded, heatmap or side-by-side");
}

Explorer::Explorer() = default;

void Explorer::openModel(const std::filesystem::path& path) {
  // Everything that can fail happens before the current model is touched.
  auto model = std::make_shared<MorphableModel>(MorphableModel::load(path));
  setModel(std::move(model), path.filename().string());
  modelPath_ = path;
}

void Explorer::setModel(std::shared_ptr<MorphableModel> model, const std::string& displayName) {
  if (!model) throw std::invalid_argument("Explorer::setModel: no model");
  const AutoencoderPart& part = *model->checkpoint().autoencoder;
  LatentGaussian gaussian = LatentGaussian::fromStatistics(part.latentStatistics);
  std::shared_ptr<MeshGenerator> generator =
      model->checkpoint().generator ? std::make_shared<MeshGenerator>(model->checkpoint()) : nullptr;
  const bool keepDataset = dataset_ && dataset_->templateMesh.vertexCount() == model->vertexCount() &&
                           dataset_->templateMesh.triangles == model->checkpoint().templateMesh.triangles;
  model_ = std::move(model);
  gaussian_ = std::move(gaussian);
  generator_ = std::move(generator);
  modelName_ = displayName;
  modelPath_.clear();
  if (!keepDataset) {
    dataset_.reset();
    datasetName_.clear();
  }
  resetForModel();
}

void Explorer::updateModel(std::shared_ptr<MorphableModel> model, const std::string& displayName) {
  if (!model) throw std::invalid_argument("Explorer::updateModel: no model");
  const bool sameShape = model_ && model->latentSize() == model_->latentSize() &&
                         model->vertexCount() == model_->vertexCount() &&
                         model->checkpoint().templateMesh.triangles == model_->checkpoint().templateMesh.triangles;
  if (!sameShape) {
    setModel(std::move(model), displayName);
    return;
  }
  const std::vector<float> sliders = slidersFromCode(code_);
  model_ = std::move(model);
  gaussian_ = LatentGaussian::fromStatistics(model_->checkpoint().autoencoder->latentStatistics);
  generator_ = model_->checkpoint().generator ? std::make_shared<MeshGenerator>(model_->checkpoint()) : nullptr;
  modelName_ = displayName;
  modelPath_.clear();
  meanErrorNetwork_.clear();
  meanErrorPca_.clear();
  hover_.reset();
  refitSemanticDirections();
  if (selected_ && sampleCount(selected_->split) > selected_->index) {
    const float* truth = samplePositions(*selected_);
    code_ = model_->encode(truth, 1);
    selectedCode_ = code_;
    selectedNetwork_ = model_->decode(code_.data(), 1);
    selectedPca_ = reconstruct(truth, Reconstructor::Pca);
  } else {
    clearSelection();
    code_ = codeFromSliders(sliders);
  }
  // Earlier codes belong to the earlier weights.
  history_.reset(code_);
  viewsDirty_ = true;
}

void Explorer::resetForModel() {
  const int d = latentSize();
  code_ = gaussian_.mean;
  locked_.assign(static_cast<size_t>(d), 0);
  history_.reset(code_);
  selected_.reset();
  selectedNetwork_.clear();
  selectedPca_.clear();
  selectedCode_.clear();
  meanErrorNetwork_.clear();
  meanErrorPca_.clear();
  generated_ = MeshSet{};
  interpolation_ = InterpolationState{};
  analogy_ = AnalogyState{};
  hover_.reset();
  refitSemanticDirections();
  viewsDirty_ = true;
}

std::string Explorer::units() const {
  const std::string value = model_ ? metadataValue(model_->checkpoint().metadata, "units") : std::string();
  return value.empty() ? "units" : value;
}

std::vector<std::pair<std::string, std::string>> Explorer::modelSummary() const {
  std::vector<std::pair<std::string, std::string>> lines;
  if (!model_) return lines;
  const Checkpoint& checkpoint = model_->checkpoint();
  const Architecture& architecture = model_->architecture();
  auto join = [](const std::vector<int>& values) {
    std::string text;
    for (size_t i = 0; i < values.size(); ++i) text += (i ? "," : "") + std::to_string(values[i]);
    return text;
  };
  auto millimetres = [&](const std::string& value) {
    if (value.empty()) return std::string("-");
    char text[64];
    std::snprintf(text, sizeof text, "%.3f %s", std::atof(value.c_str()), units().c_str());
    return std::string(text);
  };
  lines.emplace_back("file", modelName_);
  const std::string convolution =
      architecture.usesSpirals() ? "spiral" : "Chebyshev K=" + std::to_string(architecture.chebOrder);
  lines.emplace_back("network", architecture.preset + " (" + convolution + "), latent " +
                                    std::to_string(architecture.latentSize) + ", " +
                                    std::to_string(parameterCount(*model_->network())) + " parameters");
  lines.emplace_back("filters", "[" + join(architecture.encoderFilters) + "] / [" + join(architecture.decoderFilters) + "]");
  lines.emplace_back("vertices", std::to_string(model_->vertexCount()));
  lines.emplace_back("levels", std::to_string(checkpoint.hierarchy.levels.size()) + " (x" + join(architecture.factors) +
                                   " fewer vertices)");
  const std::string epochs = metadataValue(checkpoint.metadata, "epochs");
  const std::string best = metadataValue(checkpoint.metadata, "best_epoch");
  if (!epochs.empty()) lines.emplace_back("trained", epochs + " epochs (best " + (best.empty() ? "-" : best) + ")");
  const std::string dataset = metadataValue(checkpoint.metadata, "dataset");
  if (!dataset.empty()) lines.emplace_back("data", withoutFolders(dataset));
  lines.emplace_back("test error",
                     "network " + millimetres(metadataValue(checkpoint.metadata, "test_error_network")) + ", PCA " +
                         millimetres(metadataValue(checkpoint.metadata, "test_error_pca")));
  lines.emplace_back("bundled", std::to_string(checkpoint.sampleMeshes.count) + " test meshes");
  lines.emplace_back("GAN", checkpoint.generator ? "generator included" : "none");
  return lines;
}

void Explorer::openDataset(const DatasetSource& source) {
  if (!model_) throw std::runtime_error("open a model before a dataset");
  adoptDataset(loadDataset(source),
               source.directory.empty() ? source.trainNpy.parent_path().string() : source.directory.string());
}

void Explorer::adoptDataset(Dataset dataset, const std::string& name) {
  if (!model_) throw std::runtime_error("open a model before a dataset");
  const Mesh& topology = model_->checkpoint().templateMesh;
  if (dataset.vertexCount() != topology.vertexCount()) {
    throw std::runtime_error("dataset " + dataset.description + ": expected " +
                             std::to_string(topology.vertexCount()) + " vertices (the model's template), found " +
                             std::to_string(dataset.vertexCount()));
  }
  if (dataset.templateMesh.triangles != topology.triangles) {
    throw std::runtime_error("dataset " + dataset.description +
                             ": its template's faces differ from the model's (not the same topology)");
  }
  dataset_ = std::move(dataset);
  datasetName_ = name;
  if (selected_ && selected_->split != SampleSplit::Bundled) clearSelection();
  meanErrorNetwork_.clear();
  meanErrorPca_.clear();
  refitSemanticDirections();
  viewsDirty_ = true;
}

void Explorer::setCode(const std::vector<float>& code, bool recordUndo) {
  if (static_cast<int>(code.size()) != latentSize()) {
    throw std::runtime_error("latent code: expected " + std::to_string(latentSize()) + " values, found " +
                             std::to_string(code.size()));
  }
  for (float value : code) {
    if (!std::isfinite(value)) throw std::runtime_error("latent code: values must be finite");
  }
  code_ = code;
  if (recordUndo) history_.record(code_);
  codeChanged();
}

void Explorer::setSliderRange(float sigmas) {
  sliderRange_ = std::clamp(sigmas, 0.5f, 10.0f);
}

std::vector<float> Explorer::slidersFromCode(const std::vector<float>& code) const {
  return basis_ == SliderBasis::Axes ? gaussian_.axisSigmasFromCode(code) : gaussian_.principalSigmasFromCode(code);
}

std::vector<float> Explorer::codeFromSliders(const std::vector<float>& sliders) const {
  return basis_ == SliderBasis::Axes ? gaussian_.codeFromAxisSigmas(sliders)
                                     : gaussian_.codeFromPrincipalSigmas(sliders);
}

float Explorer::sliderValue(int index) const {
  if (index < 0 || index >= latentSize()) return 0.0f;
  return slidersFromCode(code_)[static_cast<size_t>(index)];
}

Explorer::CodeDistance Explorer::codeDistance() const {
  CodeDistance distance;
  if (!hasModel()) return distance;
  const std::vector<float> principal = gaussian_.principalSigmasFromCode(code_);
  double squares = 0;
  for (size_t k = 0; k < principal.size(); ++k) {
    squares += static_cast<double>(principal[k]) * principal[k];
    if (std::fabs(principal[k]) > std::fabs(distance.furthestSigma)) {
      distance.furthestPrincipal = static_cast<int>(k);
      distance.furthestSigma = principal[k];
    }
  }
  distance.mahalanobis = static_cast<float>(std::sqrt(squares));
  return distance;
}

void Explorer::setSliderValue(int index, float sigmas) {
  if (index < 0 || index >= latentSize() || !std::isfinite(sigmas)) return;
  std::vector<float> sliders = slidersFromCode(code_);
  sliders[static_cast<size_t>(index)] = sigmas;
  code_ = codeFromSliders(sliders);
  codeChanged();
}

void Explorer::commitEdit() {
  history_.record(code_);
}

bool Explorer::isLocked(int index) const {
  return index >= 0 && index < latentSize() && locked_[static_cast<size_t>(index)] != 0;
}

void Explorer::setLocked(int index, bool locked) {
  if (index >= 0 && index < latentSize()) locked_[static_cast<size_t>(index)] = locked ? 1 : 0;
}

void Explorer::resetToMean() {
  if (!model_) return;
  std::vector<float> sliders = slidersFromCode(code_);
  for (size_t i = 0; i < sliders.size(); ++i) {
    if (!locked_[i]) sliders[i] = 0.0f;
  }
  setCode(codeFromSliders(sliders));
}

void Explorer::randomiseSliders() {
  if (!model_) return;
  std::vector<float> sliders = slidersFromCode(code_);
  for (size_t i = 0; i < sliders.size(); ++i) {
    if (!locked_[i]) sliders[i] = std::clamp(static_cast<float>(random_.normal()), -sliderRange_, sliderRange_);
  }
  setCode(codeFromSliders(sliders));
}

void Explorer::undo() {
  if (!history_.canUndo()) return;
  code_ = history_.undo();
  codeChanged();
}

void Explorer::redo() {
  if (!history_.canRedo()) return;
  code_ = history_.redo();
  codeChanged();
}

void Explorer::setCodeText(const std::string& text) {
  setCode(parseCode(text, latentSize()));
}

void Explorer::refitSemanticDirections() {
  semantic_.clear();
  if (!model_) return;
  const AutoencoderPart& part = *model_->checkpoint().autoencoder;
  if (!part.semanticDirections.empty()) {
    semantic_ = part.semanticDirections;
    return;
  }
  // No directions in the file: fit them on the opened dataset's training codes, if it records attributes.
  if (!dataset_ || dataset_->attributeNames.empty() || dataset_->train.attributes.empty()) return;
  const MeshSet& train = dataset_->train;
  const size_t names = dataset_->attributeNames.size();
  const size_t count = std::min(train.count, kSemanticFitMeshes);
  if (count < 2 * (names + 1)) return;
  const size_t stride = train.count / count;
  std::vector<float> positions, attributes;
  positions.reserve(count * model_->vertexCount() * 3);
  for (size_t i = 0; i < count; ++i) {
    const float* mesh = train.mesh(i * stride, model_->vertexCount());
    positions.insert(positions.end(), mesh, mesh + model_->vertexCount() * 3);
    const float* values = train.attributes.data() + i * stride * names;
    attributes.insert(attributes.end(), values, values + names);
  }
  const std::vector<float> codes = model_->encode(positions.data(), count);
  semantic_ = fitSemanticDirections(codes.data(), count, latentSize(), attributes.data(), dataset_->attributeNames);
}

float Explorer::semanticValue(size_t index) const {
  if (index >= semantic_.size()) return 0.0f;
  return readAttribute(code_, semantic_[index]);
}

void Explorer::setSemanticValue(size_t index, float value) {
  if (index >= semantic_.size() || !std::isfinite(value)) return;
  code_ = withAttribute(code_, semantic_[index], value);
  codeChanged();
}

size_t Explorer::sampleCount(SampleSplit split) const {
  switch (split) {
    case SampleSplit::Bundled: return model_ ? model_->checkpoint().sampleMeshes.count : 0;
    case SampleSplit::Train: return dataset_ ? dataset_->train.count : 0;
    case SampleSplit::Test: return dataset_ ? dataset_->test.count : 0;
    case SampleSplit::Generated: return generated_.count;
  }
  return 0;
}

namespace {

const MeshSet* meshSetOf(const MorphableModel* model, const std::optional<Dataset>& dataset,
                         const MeshSet& generated, SampleSplit split) {
  switch (split) {
    case SampleSplit::Bundled: return model ? &model->checkpoint().sampleMeshes : nullptr;
    case SampleSplit::Train: return dataset ? &dataset->train : nullptr;
    case SampleSplit::Test: return dataset ? &dataset->test : nullptr;
    case SampleSplit::Generated: return &generated;
  }
  return nullptr;
}

}  // namespace

std::string Explorer::sampleLabel(const SampleRef& sample) const {
  const MeshSet* set = meshSetOf(model_.get(), dataset_, generated_, sample.split);
  if (!set || sample.index >= set->count) return formatSampleRef(sample) + " (missing)";
  if (sample.index < set->labels.size() && !set->labels[sample.index].empty()) {
    return sample.split == SampleSplit::Bundled ? "model file: " + set->labels[sample.index]
                                                : set->labels[sample.index];
  }
  return formatSampleRef(sample);
}

std::vector<std::pair<std::string, float>> Explorer::sampleAttributes(const SampleRef& sample) const {
  std::vector<std::pair<std::string, float>> values;
  const MeshSet* set = meshSetOf(model_.get(), dataset_, generated_, sample.split);
  if (!set || sample.index >= set->count || set->attributes.empty()) return values;
  if (sample.split == SampleSplit::Generated) return values;
  const std::vector<std::string>& names =
      sample.split == SampleSplit::Bundled ? model_->checkpoint().sampleAttributeNames : dataset_->attributeNames;
  for (size_t i = 0; i < names.size(); ++i) {
    values.emplace_back(names[i], set->attributes[sample.index * names.size() + i]);
  }
  return values;
}

const float* Explorer::samplePositions(const SampleRef& sample) const {
  const MeshSet* set = meshSetOf(model_.get(), dataset_, generated_, sample.split);
  if (!set || sample.index >= set->count) {
    throw std::runtime_error("sample " + formatSampleRef(sample) + ": there are " +
                             std::to_string(set ? set->count : 0) + " meshes in that split" +
                             ((sample.split == SampleSplit::Train || sample.split == SampleSplit::Test) && !dataset_
                                  ? " (no dataset is open)"
                                  : ""));
  }
  return set->mesh(sample.index, model_->vertexCount());
}

std::vector<float> Explorer::sampleCode(const SampleRef& sample) {
  return model_->encode(samplePositions(sample), 1);
}

void Explorer::selectSample(const SampleRef& sample) {
  const float* truth = samplePositions(sample);
  std::vector<float> code = model_->encode(truth, 1);
  selectedNetwork_ = model_->decode(code.data(), 1);
  selectedPca_ = reconstruct(truth, Reconstructor::Pca);
  selectedCode_ = code;
  selected_ = sample;
  setCode(code);
}

void Explorer::clearSelection() {
  selected_.reset();
  selectedNetwork_.clear();
  selectedPca_.clear();
  selectedCode_.clear();
  viewsDirty_ = true;
}

std::vector<float> Explorer::reconstruct(const float* positions, Reconstructor reconstructor) {
  if (reconstructor == Reconstructor::Network) {
    const std::vector<float> code = model_->encode(positions, 1);
    return model_->decode(code.data(), 1);
  }
  if (!model_->checkpoint().pca) return {};
  const std::vector<float> code = model_->pcaEncode(positions, 1);
  return model_->pcaDecode(code.data(), 1);
}

std::string Explorer::interpolationMissing() const {
  if (!interpolation_.from) return "choose mesh A";
  if (!interpolation_.to) return "choose mesh B";
  return {};
}

void Explorer::setInterpolationAlpha(float alpha, bool recordUndo) {
  interpolation_.alpha = alpha;
  if (!interpolationMissing().empty() || !model_) return;
  setCode(interpolateCodes(sampleCode(*interpolation_.from), sampleCode(*interpolation_.to), alpha), recordUndo);
}

void Explorer::advanceInterpolation(double seconds) {
  if (!interpolation_.playing || !interpolationMissing().empty()) return;
  const float step = static_cast<float>(seconds / std::max(0.1f, interpolation_.secondsPerCycle)) * 2.0f;
  float alpha = interpolation_.alpha + (playForward_ ? step : -step);
  if (alpha >= 1.0f) alpha = 1.0f, playForward_ = false;
  if (alpha <= 0.0f) alpha = 0.0f, playForward_ = true;
  setInterpolationAlpha(alpha, false);
}

std::string Explorer::analogyMissing() const {
  if (!analogy_.a) return "choose mesh A";
  if (!analogy_.b) return "choose mesh B";
  if (!analogy_.c) return "choose mesh C";
  return {};
}

void Explorer::applyAnalogy() {
  if (!analogyMissing().empty() || !model_) return;
  setCode(analogyCode(sampleCode(*analogy_.a), sampleCode(*analogy_.b), sampleCode(*analogy_.c)));
}

void Explorer::sampleFromPrior(float truncation) {
  if (!model_) return;
  setCode(gaussian_.sample(random_, truncation));
}

int64_t Explorer::mixtureComponents() const {
  if (!model_ || !model_->checkpoint().autoencoder || !model_->checkpoint().autoencoder->latentMixture) return 0;
  return model_->checkpoint().autoencoder->latentMixture->components();
}

void Explorer::sampleFromMixture(float truncation) {
  if (mixtureComponents() == 0) throw std::runtime_error("this model file has no latent Gaussian mixture");
  const torch::Tensor code =
      latentCodes(model_->checkpoint(), SampleSource::AutoencoderMixture, 1, random_.nextU64(), truncation);
  setCode(std::vector<float>(code.data_ptr<float>(), code.data_ptr<float>() + code.numel()));
}

bool Explorer::hasLatentGan() const {
  return model_ && model_->checkpoint().autoencoder && model_->checkpoint().autoencoder->latentGan;
}

void Explorer::sampleFromLatentGan(float truncation) {
  if (!hasLatentGan()) throw std::runtime_error("this model file has no latent GAN");
  const torch::Tensor code =
      latentCodes(model_->checkpoint(), SampleSource::LatentGan, 1, random_.nextU64(), truncation);
  setCode(std::vector<float>(code.data_ptr<float>(), code.data_ptr<float>() + code.numel()));
}

void Explorer::sampleFromGenerator(float truncation) {
  if (!model_ || !generator_) throw std::runtime_error("this model file has no GAN generator");
  // Earlier samples stay pickable for interpolation and analogy; the oldest go beyond this many.
  constexpr size_t kKeptSamples = 256;
  const size_t stride = model_->vertexCount() * 3;
  if (generated_.count == kKeptSamples) {
    generated_.positions.erase(generated_.positions.begin(), generated_.positions.begin() + static_cast<long>(stride));
    generated_.labels.erase(generated_.labels.begin());
    --generated_.count;
    // Indices into the split moved: forget the choices that pointed into it.
    auto forget = [](std::optional<SampleRef>& choice) {
      if (choice && choice->split == SampleSplit::Generated) choice.reset();
    };
    for (auto* choice : {&interpolation_.from, &interpolation_.to, &analogy_.a, &analogy_.b, &analogy_.c}) forget(*choice);
    if (selected_ && selected_->split == SampleSplit::Generated) clearSelection();
  }
  const uint64_t seed = generatorSeed_++;
  const std::vector<float> mesh = generator_->sample(1, seed, truncation);
  generated_.positions.insert(generated_.positions.end(), mesh.begin(), mesh.end());
  char label[96];
  std::snprintf(label, sizeof label, "GAN sample, seed %llu, truncation %.2f", static_cast<unsigned long long>(seed),
                truncation);
  generated_.labels.emplace_back(label);
  ++generated_.count;
  selectSample(SampleRef{SampleSplit::Generated, generated_.count - 1});
}

namespace {

ExportInfo exportInfoOf(const MorphableModel& model, const std::string& modelName, const std::string& name) {
  ExportInfo info;
  info.name = name;
  info.properties.emplace_back("model_file", modelName);
  info.modelMetadata = model.checkpoint().metadata;
  return info;
}

}  // namespace

void Explorer::exportCurrentMesh(const std::filesystem::path& path, const MeshExportChoice& choice) {
  if (!model_) throw std::runtime_error("no model is open");
  const std::vector<Triangle>& triangles = model_->checkpoint().templateMesh.triangles;
  const ExportScale scale = exportScaleFor(exportFormatForPath(path), units(), choice.scale);
  ExportInfo info =
      exportInfoOf(*model_, modelName_, "n3dmm " + std::string(choice.withHeatmap ? "heatmap" : "decoded code"));
  info.properties.emplace_back("code", codeText());
  if (selected_) info.properties.emplace_back("selected_mesh", sampleLabel(*selected_));
  info.properties.emplace_back("scale", scale.description);
  ExportMesh mesh;
  if (!choice.withHeatmap) {
    mesh = makeExportMesh(model_->decode(code_.data(), 1), triangles);
  } else {
    const std::vector<MeshView>& shown = views();
    const auto view = std::find_if(shown.begin(), shown.end(), [&](const MeshView& v) {
      return !v.errors.empty() && v.reconstructor == choice.heatmapOf;
    });
    if (view == shown.end()) {
      throw std::runtime_error(std::string("no view shows the errors of ") +
                               (choice.heatmapOf == Reconstructor::Network ? "the network" : "PCA") +
                               ": choose the side-by-side view, or the heatmap view of it, and a mesh first");
    }
    info.properties.emplace_back("view", view->title);
    info.properties.emplace_back("colour_map", colourMapName(heatmap_.colourMap));
    info.properties.emplace_back("error_range", std::to_string(range_.first) + " .. " +
                                                    std::to_string(range_.second) + " " + units());
    mesh = makeHeatmapExportMesh(view->positions, triangles, view->errors, range_.first, range_.second,
                                 heatmap_.colourMap);
  }
  scaleCoordinates(mesh.positions, scale.factor);
  if (choice.turntableSeconds > 0) {
    const ExportFormat format = exportFormatForPath(path);
    if (format != ExportFormat::Glb && format != ExportFormat::Gltf) {
      throw std::runtime_error(path.string() + ": a turntable animation needs glTF (.glb or .gltf)");
    }
    info.properties.emplace_back("turntable_seconds", std::to_string(choice.turntableSeconds));
    writeTurntableGltf(path, mesh, choice.turntableSeconds, info);
    return;
  }
  exportMesh(path, mesh, info);
}

void Explorer::exportInterpolationWalk(const std::filesystem::path& path, int steps, float secondsPerFrame,
                                       std::optional<double> scale) {
  if (!model_) throw std::runtime_error("no model is open");
  if (const std::string missing = interpolationMissing(); !missing.empty()) {
    throw std::runtime_error("the walk needs both ends of the interpolation: " + missing);
  }
  const std::vector<float> from = sampleCode(*interpolation_.from), to = sampleCode(*interpolation_.to);
  // With extrapolation on, the walk covers the alpha slider's whole range.
  const float low = interpolation_.extrapolate ? -interpolation_.extrapolationLimit : 0.0f;
  const float high = interpolation_.extrapolate ? interpolation_.extrapolationLimit : 1.0f;
  const std::vector<std::vector<float>> codes =
      interpolationWalkCodes(interpolateCodes(from, to, low), interpolateCodes(from, to, high), steps);
  std::vector<std::string> names;
  for (int k = 0; k < steps; ++k) {
    char name[48];
    std::snprintf(name, sizeof name, "alpha %.3f", low + (high - low) * static_cast<float>(k) / static_cast<float>(steps - 1));
    names.emplace_back(name);
  }
  MorphWalk walk = decodeWalk(*model_, codes, names);
  walk.secondsPerFrame = secondsPerFrame;
  const ExportScale fileScale = exportScaleFor(exportFormatForPath(path), units(), scale);
  for (std::vector<float>& frame : walk.frames) scaleCoordinates(frame, fileScale.factor);
  ExportInfo info = exportInfoOf(*model_, modelName_, "n3dmm interpolation walk");
  info.properties.emplace_back("from", sampleLabel(*interpolation_.from));
  info.properties.emplace_back("to", sampleLabel(*interpolation_.to));
  info.properties.emplace_back("scale", fileScale.description);
  writeMorphWalkGltf(path, walk, info);
}

void Explorer::setViewMode(ViewMode mode) {
  viewMode_ = mode;
  viewsDirty_ = true;
}

std::string Explorer::testSetName() const {
  if (dataset_) return "the dataset's " + std::to_string(dataset_->test.count) + " test meshes";
  return "the model file's " + std::to_string(sampleCount(SampleSplit::Bundled)) + " test meshes";
}

const std::vector<float>& Explorer::meanTestError(Reconstructor reconstructor) {
  std::vector<float>& map = reconstructor == Reconstructor::Network ? meanErrorNetwork_ : meanErrorPca_;
  if (!map.empty() || !model_) return map;
  const MeshSet& set = dataset_ ? dataset_->test : model_->checkpoint().sampleMeshes;
  const size_t vertexCount = model_->vertexCount();
  if (set.count == 0 || (reconstructor == Reconstructor::Pca && !model_->checkpoint().pca)) return map;
  std::vector<double> sum(vertexCount, 0.0);
  for (size_t begin = 0; begin < set.count; begin += kBatch) {
    const size_t count = std::min(kBatch, set.count - begin);
    const float* truth = set.mesh(begin, vertexCount);
    std::vector<float> codes, reconstruction;
    if (reconstructor == Reconstructor::Network) {
      codes = model_->encode(truth, count);
      reconstruction = model_->decode(codes.data(), count);
    } else {
      codes = model_->pcaEncode(truth, count);
      reconstruction = model_->pcaDecode(codes.data(), count);
    }
    const ReconstructionErrors errors = reconstructionErrors(truth, reconstruction.data(), count, vertexCount);
    for (size_t v = 0; v < vertexCount; ++v) sum[v] += errors.perVertexMean[v] * static_cast<double>(count);
  }
  map.resize(vertexCount);
  for (size_t v = 0; v < vertexCount; ++v) map[v] = static_cast<float>(sum[v] / static_cast<double>(set.count));
  return map;
}

bool Explorer::viewsShowHeatmap() const {
  return viewMode_ != ViewMode::Shaded;
}

const std::vector<MeshView>& Explorer::views() {
  if (viewsDirty_) rebuildViews();
  return views_;
}

void Explorer::rebuildViews() {
  viewsDirty_ = false;
  ++viewsVersion_;
  views_.clear();
  hover_.reset();
  if (!model_) return;
  const size_t vertexCount = model_->vertexCount();
  const auto start = std::chrono::steady_clock::now();
  std::vector<float> decoded = model_->decode(code_.data(), 1);
  lastDecodeMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  // Heatmap and side-by-side views need a ground truth: the selected mesh, else the first bundled one.
  // Showing it loads its code, as picking it would.
  if (viewMode_ != ViewMode::Shaded && !selected_ && heatmap_.source == HeatmapSource::Selected &&
      sampleCount(SampleSplit::Bundled) > 0) {
    selectSample(SampleRef{SampleSplit::Bundled, 0});
    viewsDirty_ = false;
    decoded = model_->decode(code_.data(), 1);
  }
  const float* truth = selected_ ? samplePositions(*selected_) : nullptr;
  auto errorsOf = [&](const std::vector<float>& positions, Reconstructor reconstructor) -> std::vector<float> {
    if (heatmap_.source == HeatmapSource::TestMean) return meanTestError(reconstructor);
    if (!truth || positions.empty()) return {};
    return perVertexErrors(truth, positions.data(), vertexCount);
  };

  // The sliders hold the selected mesh's code until an edit, interpolation, analogy or sample moves them:
  // from then on the decoded code is no reconstruction of that mesh, and has no error against it.
  const bool codeIsTheSelection = selected_ && code_ == selectedCode_;
  const std::string codeTitle =
      selected_ ? "current code (not the network's reconstruction of " + sampleLabel(*selected_) + ")"
                : "decoded code";
  switch (viewMode_) {
    case ViewMode::Shaded:
      views_.push_back({"decoded code", std::move(decoded), {}, {}, std::nullopt, 0, 0});
      break;
    case ViewMode::Heatmap: {
      const bool network = heatmap_.reconstructor == Reconstructor::Network;
      MeshView view;
      if (network && !codeIsTheSelection && heatmap_.source == HeatmapSource::Selected) {
        view.title = codeTitle;
        view.positions = std::move(decoded);
      } else {
        view.title = network ? "network" : "PCA";
        view.positions = network ? std::move(decoded) : selectedPca_;
        if (view.positions.empty()) view.positions = model_->decode(code_.data(), 1);
        view.errors = errorsOf(view.positions, heatmap_.reconstructor);
        view.reconstructor = heatmap_.reconstructor;
      }
      views_.push_back(std::move(view));
      break;
    }
    case ViewMode::SideBySide: {
      MeshView groundTruth;
      groundTruth.title = selected_ ? "ground truth: " + sampleLabel(*selected_) : "ground truth (none selected)";
      groundTruth.positions =
          truth ? std::vector<float>(truth, truth + vertexCount * 3) : model_->checkpoint().normalisation.mean;
      MeshView pca{"PCA", selectedPca_, {}, {}, Reconstructor::Pca, 0, 0};
      if (pca.positions.empty()) pca.positions = groundTruth.positions;
      pca.errors = errorsOf(pca.positions, Reconstructor::Pca);
      // The network's column is its reconstruction of the ground truth; a code moved away from it is shown
      // beside, under its own title and without errors.
      const bool edited = selected_ && !codeIsTheSelection && heatmap_.source == HeatmapSource::Selected;
      MeshView network{"network", edited ? selectedNetwork_ : decoded, {}, {}, Reconstructor::Network, 0, 0};
      network.errors = errorsOf(network.positions, Reconstructor::Network);
      views_.push_back(std::move(groundTruth));
      views_.push_back(std::move(pca));
      views_.push_back(std::move(network));
      if (edited) views_.push_back({codeTitle, std::move(decoded), {}, {}, std::nullopt, 0, 0});
      break;
    }
  }

  // One range for every view so that colours compare.
  float largest = 0.0f;
  for (MeshView& view : views_) {
    if (view.errors.empty()) continue;
    double sum = 0;
    for (float e : view.errors) {
      sum += e;
      view.largestError = std::max(view.largestError, e);
    }
    view.meanError = static_cast<float>(sum / static_cast<double>(view.errors.size()));
    largest = std::max(largest, view.largestError);
  }
  largestError_ = largest;
  range_ = heatmap_.automaticRange ? std::make_pair(0.0f, largest > 0 ? largest : 1.0f)
                                   : std::make_pair(heatmap_.low, std::max(heatmap_.high, heatmap_.low + 1e-6f));
  for (MeshView& view : views_) {
    if (view.errors.empty()) continue;
    view.colours.resize(vertexCount * 3);
    colourise(view.errors.data(), vertexCount, range_.first, range_.second, heatmap_.colourMap, view.colours.data());
  }
}

}  // namespace n3dmm
