#include "ui/sample_library.h"

#include <stdexcept>

namespace n3dmm {
namespace {

// Earlier GAN samples stay pickable for interpolation and analogy; the oldest go beyond this many.
constexpr size_t kKeptGeneratedSamples = 256;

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
    throw std::runtime_error("sample '" + text +
                             "': expected split:index with split test, train, bundled or generated");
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

void SampleLibrary::adoptDataset(Dataset dataset, const std::string& name) {
  if (!loaded_.model) throw std::runtime_error("open a model before a dataset");
  const Mesh& topology = loaded_.model->checkpoint().templateMesh;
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
}

void SampleLibrary::closeDataset() {
  dataset_.reset();
  datasetName_.clear();
}

bool SampleLibrary::addGenerated(const std::vector<float>& positions, const std::string& label) {
  const bool dropOldest = generated_.count == kKeptGeneratedSamples;
  if (dropOldest) {
    const size_t stride = loaded_.model->vertexCount() * 3;
    generated_.positions.erase(generated_.positions.begin(), generated_.positions.begin() + static_cast<long>(stride));
    generated_.labels.erase(generated_.labels.begin());
    --generated_.count;
    if (selected_ && selected_->split == SampleSplit::Generated) clearSelection();
  }
  generated_.positions.insert(generated_.positions.end(), positions.begin(), positions.end());
  generated_.labels.push_back(label);
  ++generated_.count;
  return dropOldest;
}

const MeshSet* SampleLibrary::meshSet(SampleSplit split) const {
  switch (split) {
    case SampleSplit::Bundled: return loaded_.model ? &loaded_.model->checkpoint().sampleMeshes : nullptr;
    case SampleSplit::Train: return dataset_ ? &dataset_->train : nullptr;
    case SampleSplit::Test: return dataset_ ? &dataset_->test : nullptr;
    case SampleSplit::Generated: return &generated_;
  }
  return nullptr;
}

size_t SampleLibrary::count(SampleSplit split) const {
  const MeshSet* set = meshSet(split);
  return set ? set->count : 0;
}

std::string SampleLibrary::label(const SampleRef& sample) const {
  const MeshSet* set = meshSet(sample.split);
  if (!set || sample.index >= set->count) return formatSampleRef(sample) + " (missing)";
  if (sample.index < set->labels.size() && !set->labels[sample.index].empty()) {
    return sample.split == SampleSplit::Bundled ? "model file: " + set->labels[sample.index]
                                                : set->labels[sample.index];
  }
  return formatSampleRef(sample);
}

std::vector<std::pair<std::string, float>> SampleLibrary::attributes(const SampleRef& sample) const {
  std::vector<std::pair<std::string, float>> values;
  const MeshSet* set = meshSet(sample.split);
  if (!set || sample.index >= set->count || set->attributes.empty()) return values;
  if (sample.split == SampleSplit::Generated) return values;
  const std::vector<std::string>& names = sample.split == SampleSplit::Bundled
                                              ? loaded_.model->checkpoint().sampleAttributeNames
                                              : dataset_->attributeNames;
  for (size_t i = 0; i < names.size(); ++i) {
    values.emplace_back(names[i], set->attributes[sample.index * names.size() + i]);
  }
  return values;
}

const float* SampleLibrary::positions(const SampleRef& sample) const {
  const MeshSet* set = meshSet(sample.split);
  if (!set || sample.index >= set->count) {
    throw std::runtime_error("sample " + formatSampleRef(sample) + ": there are " +
                             std::to_string(set ? set->count : 0) + " meshes in that split" +
                             ((sample.split == SampleSplit::Train || sample.split == SampleSplit::Test) && !dataset_
                                  ? " (no dataset is open)"
                                  : ""));
  }
  return set->mesh(sample.index, loaded_.model->vertexCount());
}

std::vector<float> SampleLibrary::code(const SampleRef& sample) {
  return loaded_.model->encode(positions(sample), 1);
}

void SampleLibrary::loadSelection(const SampleRef& sample, const std::vector<float>& code) {
  MorphableModel& model = *loaded_.model;
  const float* truth = positions(sample);
  selectedNetwork_ = model.decode(code.data(), 1);
  selectedPca_.clear();
  if (model.checkpoint().pca) {
    const std::vector<float> pcaCode = model.pcaEncode(truth, 1);
    selectedPca_ = model.pcaDecode(pcaCode.data(), 1);
  }
  selectedCode_ = code;
  selected_ = sample;
  ++selectionVersion_;
}

void SampleLibrary::select(const SampleRef& sample) {
  const std::vector<float> sampleCode = code(sample);
  loadSelection(sample, sampleCode);
  latent_.setCode(sampleCode);
}

void SampleLibrary::encodeSelectionAgain() {
  if (!selected_ || count(selected_->split) <= selected_->index) {
    clearSelection();
    return;
  }
  std::vector<float> sampleCode = code(*selected_);
  loadSelection(*selected_, sampleCode);
  latent_.editCode(std::move(sampleCode));
}

void SampleLibrary::clearSelection() {
  selected_.reset();
  selectedNetwork_.clear();
  selectedPca_.clear();
  selectedCode_.clear();
  ++selectionVersion_;
}

}  // namespace n3dmm
