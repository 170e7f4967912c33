#include "ui/view_set.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "model/metrics/reconstruction_error.h"
#include "model/nn/cpu_parallel.h"

namespace n3dmm {
namespace {

constexpr size_t kBatch = 64;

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

void ViewSet::setViewMode(ViewMode mode) {
  viewMode_ = mode;
  settingsChanged_ = true;
}

void ViewSet::measuresChanged() {
  meanErrorNetwork_.clear();
  meanErrorPca_.clear();
  settingsChanged_ = true;
}

std::string ViewSet::testSetName() const {
  if (const Dataset* dataset = samples_.dataset()) {
    return "the dataset's " + std::to_string(dataset->test.count) + " test meshes";
  }
  return "the model file's " + std::to_string(samples_.count(SampleSplit::Bundled)) + " test meshes";
}

const std::vector<float>& ViewSet::meanTestError(Reconstructor reconstructor) {
  std::vector<float>& map = reconstructor == Reconstructor::Network ? meanErrorNetwork_ : meanErrorPca_;
  MorphableModel* model = loaded_.model.get();
  if (!map.empty() || !model) return map;
  const MeshSet& set = samples_.dataset() ? samples_.dataset()->test : model->checkpoint().sampleMeshes;
  const size_t vertexCount = model->vertexCount();
  if (set.count == 0 || (reconstructor == Reconstructor::Pca && !model->checkpoint().pca)) return map;
  std::vector<double> sum(vertexCount, 0.0);
  for (size_t begin = 0; begin < set.count; begin += kBatch) {
    const size_t count = std::min(kBatch, set.count - begin);
    const float* truth = set.mesh(begin, vertexCount);
    std::vector<float> codes, reconstruction;
    if (reconstructor == Reconstructor::Network) {
      codes = model->encode(truth, count);
      reconstruction = model->decode(codes.data(), count);
    } else {
      codes = model->pcaEncode(truth, count);
      reconstruction = model->pcaDecode(codes.data(), count);
    }
    const ReconstructionErrors errors = reconstructionErrors(truth, reconstruction.data(), count, vertexCount);
    for (size_t v = 0; v < vertexCount; ++v) sum[v] += errors.perVertexMean[v] * static_cast<double>(count);
  }
  map.resize(vertexCount);
  for (size_t v = 0; v < vertexCount; ++v) map[v] = static_cast<float>(sum[v] / static_cast<double>(set.count));
  return map;
}

bool ViewSet::changedSinceBuilt() const {
  return settingsChanged_ || builtCodeVersion_ != latent_.codeVersion() ||
         builtSelectionVersion_ != samples_.selectionVersion();
}

void ViewSet::rememberSources() {
  settingsChanged_ = false;
  builtCodeVersion_ = latent_.codeVersion();
  builtSelectionVersion_ = samples_.selectionVersion();
}

const std::vector<MeshView>& ViewSet::views() {
  if (changedSinceBuilt()) rebuildViews();
  return views_;
}

bool ViewSet::codeIsTheSelection() const {
  return samples_.selected() && latent_.code() == samples_.selectedCode();
}

std::vector<float> ViewSet::decodeCode() {
  // A mesh of a few thousand vertices decodes fastest on this thread alone: waking the other cores for each
  // layer costs more than they save, and the software rasteriser wants them (bundled model: frame p95 13.4
  // against 16.9 ms on 2 cores). A large one takes every core (101,841 vertices: 11.6 against 15.6 ms).
  constexpr size_t kVerticesForAllCores = 20000;
  const ScopedThreadCount threads(loaded_.model->vertexCount() >= kVerticesForAllCores ? 0 : 1);
  const auto start = std::chrono::steady_clock::now();
  std::vector<float> decoded = loaded_.model->decode(latent_.code().data(), 1);
  lastDecodeMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return decoded;
}

std::vector<float> ViewSet::errorsOf(const std::vector<float>& positions, Reconstructor reconstructor) {
  if (heatmap_.source == HeatmapSource::TestMean) return meanTestError(reconstructor);
  if (!samples_.selected() || positions.empty()) return {};
  return perVertexErrors(samples_.positions(*samples_.selected()), positions.data(), loaded_.model->vertexCount());
}

// The title of the decoded code when it is no reconstruction of the selected mesh: it has no error against it.
std::string ViewSet::codeTitle() const {
  const std::optional<SampleRef>& selected = samples_.selected();
  return selected ? "current code (not the network's reconstruction of " + samples_.label(*selected) + ")"
                  : "decoded code";
}

MeshView ViewSet::heatmapView(std::vector<float> decoded) {
  const bool network = heatmap_.reconstructor == Reconstructor::Network;
  MeshView view;
  if (network && !codeIsTheSelection() && heatmap_.source == HeatmapSource::Selected) {
    view.title = codeTitle();
    view.positions = std::move(decoded);
    return view;
  }
  view.title = network ? "network" : "PCA";
  view.positions = network ? std::move(decoded) : samples_.selectedPca();
  if (view.positions.empty()) view.positions = loaded_.model->decode(latent_.code().data(), 1);
  view.errors = errorsOf(view.positions, heatmap_.reconstructor);
  view.reconstructor = heatmap_.reconstructor;
  return view;
}

void ViewSet::addSideBySideViews(std::vector<float> decoded) {
  const std::optional<SampleRef>& selected = samples_.selected();
  MeshView groundTruth;
  groundTruth.title = selected ? "ground truth: " + samples_.label(*selected) : "ground truth (none selected)";
  if (selected) {
    const float* truth = samples_.positions(*selected);
    groundTruth.positions.assign(truth, truth + loaded_.model->vertexCount() * 3);
  } else {
    groundTruth.positions = loaded_.model->checkpoint().normalisation.mean;
  }
  MeshView pca{"PCA", samples_.selectedPca(), {}, {}, Reconstructor::Pca, 0, 0};
  if (pca.positions.empty()) pca.positions = groundTruth.positions;
  pca.errors = errorsOf(pca.positions, Reconstructor::Pca);
  // The network's column is its reconstruction of the ground truth; a code moved away from it is shown
  // beside, under its own title and without errors.
  const bool edited = selected && !codeIsTheSelection() && heatmap_.source == HeatmapSource::Selected;
  MeshView network{"network", edited ? samples_.selectedNetwork() : decoded, {}, {}, Reconstructor::Network, 0, 0};
  network.errors = errorsOf(network.positions, Reconstructor::Network);
  views_.push_back(std::move(groundTruth));
  views_.push_back(std::move(pca));
  views_.push_back(std::move(network));
  if (edited) views_.push_back({codeTitle(), std::move(decoded), {}, {}, std::nullopt, 0, 0});
}

// One range for every view so that colours compare.
void ViewSet::colourViews() {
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
  const size_t vertexCount = loaded_.model->vertexCount();
  for (MeshView& view : views_) {
    if (view.errors.empty()) continue;
    view.colours.resize(vertexCount * 3);
    colourise(view.errors.data(), vertexCount, range_.first, range_.second, heatmap_.colourMap, view.colours.data());
  }
}

void ViewSet::rebuildViews() {
  rememberSources();
  ++viewsVersion_;
  views_.clear();
  hover_.reset();
  if (!loaded_.model) return;
  std::vector<float> decoded = decodeCode();
  // Heatmap and side-by-side views need a ground truth: the selected mesh, else the first bundled one.
  // Showing it loads its code, as picking it would.
  if (viewMode_ != ViewMode::Shaded && !samples_.selected() && heatmap_.source == HeatmapSource::Selected &&
      samples_.count(SampleSplit::Bundled) > 0) {
    samples_.select(SampleRef{SampleSplit::Bundled, 0});
    rememberSources();
    decoded = loaded_.model->decode(latent_.code().data(), 1);
  }
  switch (viewMode_) {
    case ViewMode::Shaded: views_.push_back({"decoded code", std::move(decoded), {}, {}, std::nullopt, 0, 0}); break;
    case ViewMode::Heatmap: views_.push_back(heatmapView(std::move(decoded))); break;
    case ViewMode::SideBySide: addSideBySideViews(std::move(decoded)); break;
  }
  colourViews();
}

}  // namespace n3dmm
