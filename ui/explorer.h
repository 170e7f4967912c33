#pragma once
// The explorer's state and every operation on it, without any GL or ImGui: panels call these, the app
// turns views() into GPU meshes, and tests drive it directly. The current latent code is the one source
// of truth: sliders, semantic sliders, interpolation, analogy and sampling all read and write it.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/core/colour_map.h"
#include "model/core/random.h"
#include "model/data/dataset.h"
#include "model/inference/latent_space.h"
#include "model/inference/morphable_model.h"
#include "model/inference/mesh_generator.h"
#include "model/latent/semantic_directions.h"
#include "ui/latent_history.h"

namespace n3dmm {

// Where a mesh to show comes from: the test meshes stored in the model file, an opened dataset, or the
// meshes the file's GAN generator produced in this session.
enum class SampleSplit { Bundled, Train, Test, Generated };
struct SampleRef {
  SampleSplit split = SampleSplit::Bundled;
  size_t index = 0;
  bool operator==(const SampleRef& other) const { return split == other.split && index == other.index; }
  bool operator!=(const SampleRef& other) const { return !(*this == other); }
};
const char* splitName(SampleSplit split);
// "test:12", "train:3", "bundled:0" (also accepted: "sample:0"), "generated:0"; throws std::runtime_error
// otherwise.
SampleRef parseSampleRef(const std::string& text);
std::string formatSampleRef(const SampleRef& sample);

enum class ViewMode { Shaded, Heatmap, SideBySide };
enum class SliderBasis { Axes, Principal };
enum class HeatmapSource { Selected, TestMean };  // the selected mesh's error, or the mean over the test set
enum class Reconstructor { Network, Pca };
const char* viewModeName(ViewMode mode);
ViewMode parseViewMode(const std::string& text);  // shaded, heatmap, side-by-side

struct HeatmapSettings {
  ColourMap colourMap = ColourMap::Viridis;
  bool automaticRange = true;  // 0 .. the largest error shown in any view
  float low = 0.0f, high = 2.0f;  // fixed range, data units
  HeatmapSource source = HeatmapSource::Selected;
  Reconstructor reconstructor = Reconstructor::Network;  // of the single heatmap view
};

// One mesh to draw: positions in the template's topology, optional per-vertex colours and errors.
struct MeshView {
  std::string title;
  std::vector<float> positions;  // V * 3
  std::vector<float> colours;    // V * 3 sRGB, empty: the surface colour
  std::vector<float> errors;     // V, data units, empty when the view has none
  std::optional<Reconstructor> reconstructor;  // what made the view's mesh; none for ground truth and codes
  float meanError = 0, largestError = 0;       // over errors, data units; 0 without errors
};

// How the Export section writes the current mesh.
struct MeshExportChoice {
  // With the heatmap's colours and raw errors: those of the view made by heatmapOf (side by side shows
  // both reconstructions; the heatmap view shows one).
  bool withHeatmap = false;
  Reconstructor heatmapOf = Reconstructor::Network;
  std::optional<double> scale;  // none: the format's convention (glTF in metres; exportScaleFor)
  float turntableSeconds = 0;    // > 0, glTF only: the mesh turns once about the vertical axis this often
};

struct InterpolationState {
  std::optional<SampleRef> from, to;
  float alpha = 0.5f;
  bool extrapolate = false;         // the alpha slider spans [-limit, limit] instead of [0, 1]
  float extrapolationLimit = 2.0f;
  bool playing = false;
  float secondsPerCycle = 4.0f;
};

struct AnalogyState {
  std::optional<SampleRef> a, b, c;
};

struct HoverInfo {
  size_t view = 0;
  int32_t vertex = -1;
  float error = -1;  // < 0: the view has no errors
};

class Explorer {
 public:
  Explorer();

  // Loads a model file. On any error throws std::runtime_error and keeps the current model and state.
  void openModel(const std::filesystem::path& path);
  // Takes a model built elsewhere (the trainer's snapshot); keeps the dataset when the topology matches.
  void setModel(std::shared_ptr<MorphableModel> model, const std::string& displayName);
  // A newer version of the shown model (the next snapshot of a training run): when the latent size and
  // topology match, the user's place stays (slider positions in sigma units, locks, the selected mesh,
  // which is encoded again, interpolation and analogy choices) and everything derived from the weights is
  // recomputed; otherwise the same as setModel.
  void updateModel(std::shared_ptr<MorphableModel> model, const std::string& displayName);
  bool hasModel() const { return model_ != nullptr; }
  MorphableModel& model() { return *model_; }
  const std::string& modelName() const { return modelName_; }
  const std::filesystem::path& modelPath() const { return modelPath_; }
  const LatentGaussian& gaussian() const { return gaussian_; }
  int latentSize() const { return hasModel() ? model_->latentSize() : 0; }
  // Architecture, sizes, training data and errors, as label/value lines.
  std::vector<std::pair<std::string, std::string>> modelSummary() const;
  // The unit of the data's coordinates (the file's "units" metadata, e.g. "mm"), else "units".
  std::string units() const;

  // Opens a dataset of the model's topology (same vertex count and faces); throws and keeps the current one.
  void openDataset(const DatasetSource& source);
  // The same for a dataset read elsewhere (DatasetLoader's thread); name is what the Dataset section shows.
  void adoptDataset(Dataset dataset, const std::string& name);
  bool hasDataset() const { return dataset_.has_value(); }
  const Dataset* dataset() const { return dataset_ ? &*dataset_ : nullptr; }
  const std::string& datasetName() const { return datasetName_; }

  // Latent code and sliders.
  const std::vector<float>& code() const { return code_; }
  void setCode(const std::vector<float>& code, bool recordUndo = true);  // throws for a wrong size
  SliderBasis sliderBasis() const { return basis_; }
  void setSliderBasis(SliderBasis basis) { basis_ = basis; }
  float sliderRange() const { return sliderRange_; }
  void setSliderRange(float sigmas);  // clamped to [0.5, 10]
  float sliderValue(int index) const;  // sigma units, in the current basis
  // Moves one slider during a drag; commitEdit() records the finished edit for undo.
  void setSliderValue(int index, float sigmas);
  void commitEdit();
  bool isLocked(int index) const;
  void setLocked(int index, bool locked);
  void resetToMean();        // unlocked sliders to 0
  void randomiseSliders();   // unlocked sliders drawn from N(0, 1), clamped to the range
  void undo();
  void redo();
  bool canUndo() const { return history_.canUndo(); }
  bool canRedo() const { return history_.canRedo(); }
  // Where the code sits in the training codes' Gaussian: its Mahalanobis distance from the mean and the
  // principal coordinate furthest out (sigma units, signed). Sliders along the axes can combine into a code
  // far outside the training distribution that no single slider shows.
  struct CodeDistance {
    float mahalanobis = 0;
    int furthestPrincipal = 0;
    float furthestSigma = 0;
  };
  CodeDistance codeDistance() const;
  // The code as text, and back (throws std::runtime_error naming the problem; the code stays).
  std::string codeText() const { return formatCode(code_); }
  void setCodeText(const std::string& text);

  // Semantic sliders: the model file's directions, or ones fitted on the opened dataset's training codes.
  const std::vector<SemanticDirection>& semanticDirections() const { return semantic_; }
  float semanticValue(size_t index) const;  // the attribute the current code shows, natural units
  void setSemanticValue(size_t index, float value);  // moves the code until it reads value

  // Meshes to pick: the model file's test meshes, and the dataset's splits when one is open.
  size_t sampleCount(SampleSplit split) const;
  std::string sampleLabel(const SampleRef& sample) const;
  // The attributes of a sample as "name=value" pairs (empty when none are recorded).
  std::vector<std::pair<std::string, float>> sampleAttributes(const SampleRef& sample) const;
  const float* samplePositions(const SampleRef& sample) const;  // throws for an unknown sample
  std::vector<float> sampleCode(const SampleRef& sample);       // the network's code
  // Shows the sample's ground truth and reconstructions and loads its code into the sliders.
  void selectSample(const SampleRef& sample);
  void clearSelection();
  const std::optional<SampleRef>& selectedSample() const { return selected_; }

  // Latent operations; each result becomes the current code (undoable).
  InterpolationState& interpolation() { return interpolation_; }
  const InterpolationState& interpolation() const { return interpolation_; }
  void setInterpolationAlpha(float alpha, bool recordUndo);  // needs both ends chosen
  void advanceInterpolation(double seconds);  // while playing: ping-pong over [0, 1]
  AnalogyState& analogy() { return analogy_; }
  void applyAnalogy();  // needs A, B and C
  void sampleFromPrior(float truncation = 1.0f);
  // A code drawn from the file's Gaussian mixture of the training codes (when it has one), into the sliders.
  int64_t mixtureComponents() const;  // 0: the file has no mixture
  void sampleFromMixture(float truncation = 1.0f);
  // A code from the file's latent GAN on the training codes (when it has one), into the sliders.
  bool hasLatentGan() const;
  void sampleFromLatentGan(float truncation = 1.0f);
  // GAN samples: the file's generator draws a mesh from its prior (scaled by truncation); it joins the
  // Generated split and is selected, so its code (the encoder's) goes into the sliders.
  bool hasGenerator() const { return generator_ != nullptr; }
  void sampleFromGenerator(float truncation = 1.0f);
  // The code a pending operation would need but lacks, for the UI (empty when ready).
  std::string interpolationMissing() const;
  std::string analogyMissing() const;

  // What is drawn.
  ViewMode viewMode() const { return viewMode_; }
  void setViewMode(ViewMode mode);
  HeatmapSettings& heatmap() { return heatmap_; }
  const HeatmapSettings& heatmap() const { return heatmap_; }
  void heatmapChanged() { viewsDirty_ = true; }
  // The meshes of the current view mode, rebuilt (decoded, errors, colours) only after a change.
  const std::vector<MeshView>& views();
  uint64_t viewsVersion() const { return viewsVersion_; }
  std::pair<float, float> heatmapRange() const { return range_; }  // of the last views()
  float largestErrorShown() const { return largestError_; }         // over the last views(), data units
  bool viewsShowHeatmap() const;
  double lastDecodeMilliseconds() const { return lastDecodeMs_; }
  // Mean per-vertex error over the test meshes (the dataset's when open, else the model file's).
  const std::vector<float>& meanTestError(Reconstructor reconstructor);
  std::string testSetName() const;

  // Exports (format by extension: .obj, .ply, .glb, .gltf; atomic; throw std::runtime_error naming the
  // file). The current mesh is the decoded code, or with the heatmap the chosen reconstruction's view
  // with its colours (the shown map and range) and raw errors. The walk bakes the current interpolation
  // (A to B, or the extrapolation range) into a glTF morph-target animation of `steps` frames. Both
  // scale the coordinates as exportScaleFor says (scale: none for the format's convention).
  void exportCurrentMesh(const std::filesystem::path& path, const MeshExportChoice& choice);
  void exportInterpolationWalk(const std::filesystem::path& path, int steps, float secondsPerFrame = 0.1f,
                               std::optional<double> scale = std::nullopt);

  // Hover picking results, set by the app.
  std::optional<HoverInfo>& hover() { return hover_; }

 private:
  void resetForModel();
  void codeChanged() { viewsDirty_ = true; }
  std::vector<float> slidersFromCode(const std::vector<float>& code) const;
  std::vector<float> codeFromSliders(const std::vector<float>& sliders) const;
  void refitSemanticDirections();
  void rebuildViews();
  std::vector<float> reconstruct(const float* positions, Reconstructor reconstructor);

  std::shared_ptr<MorphableModel> model_;
  std::string modelName_;
  std::filesystem::path modelPath_;
  LatentGaussian gaussian_;
  std::optional<Dataset> dataset_;
  std::string datasetName_;

  std::vector<float> code_;
  std::vector<char> locked_;
  SliderBasis basis_ = SliderBasis::Axes;
  float sliderRange_ = 3.0f;
  LatentHistory history_;
  Random random_{0x5eed};

  std::vector<SemanticDirection> semantic_;
  std::optional<SampleRef> selected_;
  std::vector<float> selectedNetwork_, selectedPca_;  // reconstructions of the selected sample
  std::vector<float> selectedCode_;                   // its code: the sliders hold it until they are edited
  std::vector<float> meanErrorNetwork_, meanErrorPca_;
  std::shared_ptr<MeshGenerator> generator_;  // when the file has a GAN
  MeshSet generated_;
  uint64_t generatorSeed_ = 1;

  InterpolationState interpolation_;
  AnalogyState analogy_;
  bool playForward_ = true;

  ViewMode viewMode_ = ViewMode::Shaded;
  HeatmapSettings heatmap_;
  std::vector<MeshView> views_;
  bool viewsDirty_ = true;
  uint64_t viewsVersion_ = 0;
  std::pair<float, float> range_{0.0f, 1.0f};
  float largestError_ = 0.0f;
  double lastDecodeMs_ = 0;
  std::optional<HoverInfo> hover_;
};

}  // namespace n3dmm
