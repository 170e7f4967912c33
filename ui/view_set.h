#pragma once
// The view set: what is drawn (shaded, heatmap, side by side), the heatmap's settings, the meshes of the
// current mode with their errors and colours (rebuilt only when the code, the selection or a setting
// changed), the mean test error, the decode timing and the hovered vertex. The app turns views() into GPU
// meshes. Its panel is the View and heatmap section (view_set_panel.cpp).
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/core/colour_map.h"
#include "ui/latent_editor.h"
#include "ui/loaded_model.h"
#include "ui/sample_library.h"

namespace n3dmm {

class ItemLocator;
struct ExplorerSettings;

enum class ViewMode { Shaded, Heatmap, SideBySide };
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

struct HoverInfo {
  size_t view = 0;
  int32_t vertex = -1;
  float error = -1;  // < 0: the view has no errors
};

class ViewSet {
 public:
  // Heatmap and side-by-side views need a ground truth: without a selection they select the first bundled
  // mesh, so the sample library is not read-only here.
  ViewSet(const LoadedModel& loaded, const LatentEditor& latent, SampleLibrary& samples)
      : loaded_(loaded), latent_(latent), samples_(samples) {}

  ViewMode viewMode() const { return viewMode_; }
  void setViewMode(ViewMode mode);
  HeatmapSettings& heatmap() { return heatmap_; }
  const HeatmapSettings& heatmap() const { return heatmap_; }
  void heatmapChanged() { settingsChanged_ = true; }
  // The model or the dataset changed: the mean test errors are measured again and the views rebuilt.
  void measuresChanged();

  // The meshes of the current view mode, rebuilt (decoded, errors, colours) only after a change.
  const std::vector<MeshView>& views();
  uint64_t viewsVersion() const { return viewsVersion_; }
  std::pair<float, float> heatmapRange() const { return range_; }  // of the last views()
  float largestErrorShown() const { return largestError_; }         // over the last views(), data units
  bool showsHeatmap() const { return viewMode_ != ViewMode::Shaded; }
  double lastDecodeMilliseconds() const { return lastDecodeMs_; }
  // Mean per-vertex error over the test meshes (the dataset's when open, else the model file's).
  const std::vector<float>& meanTestError(Reconstructor reconstructor);
  std::string testSetName() const;
  // Hover picking results, set by the app, cleared when the views are rebuilt.
  std::optional<HoverInfo>& hover() { return hover_; }

  // The View and heatmap section comes in two parts with the window's own display and camera controls
  // between them: the view mode, then the heatmap's settings (the colour map chosen is remembered in the
  // settings), the views' mean errors and the hovered vertex.
  void buildModeUI(ItemLocator& items);
  void buildHeatmapUI(ItemLocator& items, ExplorerSettings& settings);

 private:
  bool changedSinceBuilt() const;
  void rememberSources();
  void rebuildViews();
  // The sliders hold the selected mesh's code until an edit, interpolation, analogy or sample moves them.
  bool codeIsTheSelection() const;
  std::vector<float> decodeCode();
  std::vector<float> errorsOf(const std::vector<float>& positions, Reconstructor reconstructor);
  std::string codeTitle() const;
  MeshView heatmapView(std::vector<float> decoded);
  void addSideBySideViews(std::vector<float> decoded);
  void colourViews();

  const LoadedModel& loaded_;
  const LatentEditor& latent_;
  SampleLibrary& samples_;
  ViewMode viewMode_ = ViewMode::Shaded;
  HeatmapSettings heatmap_;
  std::vector<MeshView> views_;
  // What the views were built from: a change of any makes views() build them again.
  bool settingsChanged_ = true;
  uint64_t builtCodeVersion_ = 0, builtSelectionVersion_ = 0;
  uint64_t viewsVersion_ = 0;
  std::pair<float, float> range_{0.0f, 1.0f};
  float largestError_ = 0.0f;
  double lastDecodeMs_ = 0;
  std::vector<float> meanErrorNetwork_, meanErrorPca_;
  std::optional<HoverInfo> hover_;
};

}  // namespace n3dmm
