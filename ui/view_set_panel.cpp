// View and heatmap section, the view set's parts of it: what the viewport shows (shaded, heatmap, side by
// side), and the heatmap's colour map, range and source with the views' mean errors.
#include <imgui.h>

#include <string>

#include "ui/explorer_settings.h"
#include "ui/item_locator.h"
#include "ui/view_set.h"

namespace n3dmm {

void ViewSet::buildModeUI(ItemLocator& items) {
  int mode = static_cast<int>(viewMode_);
  const char* modes[] = {"shaded", "heatmap", "side by side"};
  for (int i = 0; i < 3; ++i) {
    if (i) ImGui::SameLine();
    if (ImGui::RadioButton(modes[i], &mode, i)) setViewMode(static_cast<ViewMode>(i));
    items.note(std::string("view/mode/") + viewModeName(static_cast<ViewMode>(i)));
  }
}

void ViewSet::buildHeatmapUI(ItemLocator& items, ExplorerSettings& settings) {
  HeatmapSettings& heatmap = heatmap_;
  bool changed = false;
  if (ImGui::BeginCombo("colour map", colourMapName(heatmap.colourMap))) {
    for (ColourMap map : allColourMaps()) {
      if (ImGui::Selectable(colourMapName(map), map == heatmap.colourMap)) {
        heatmap.colourMap = map;
        settings.colourMap = colourMapName(map);
        changed = true;
      }
    }
    ImGui::EndCombo();
  }
  items.note("view/colour-map");
  changed |= ImGui::Checkbox("automatic range", &heatmap.automaticRange);
  if (!heatmap.automaticRange) {
    ImGui::SetNextItemWidth(200);
    changed |= ImGui::DragFloatRange2("range (data units)", &heatmap.low, &heatmap.high, 0.01f, 0.0f, 1000.0f,
                                      "%.2f", "%.2f");
  } else {
    ImGui::SameLine();
    ImGui::TextDisabled("%.2f .. %.2f", range_.first, range_.second);
  }
  int source = static_cast<int>(heatmap.source);
  changed |= ImGui::RadioButton("selected mesh's error", &source, 0);
  ImGui::SameLine();
  changed |= ImGui::RadioButton("mean over the test meshes", &source, 1);
  heatmap.source = static_cast<HeatmapSource>(source);
  if (viewMode_ == ViewMode::Heatmap) {
    int reconstructor = static_cast<int>(heatmap.reconstructor);
    changed |= ImGui::RadioButton("network", &reconstructor, 0);
    ImGui::SameLine();
    changed |= ImGui::RadioButton("PCA", &reconstructor, 1);
    heatmap.reconstructor = static_cast<Reconstructor>(reconstructor);
  }
  if (changed) heatmapChanged();
  if (heatmap.source == HeatmapSource::TestMean) ImGui::TextDisabled("over %s", testSetName().c_str());
  // Each view's mean error, so that a reading of the two reconstructions needs no hovering.
  for (const MeshView& view : views()) {
    if (view.errors.empty()) continue;
    ImGui::Text("%s: mean error %.3f %s, largest %.3f", view.title.c_str(), view.meanError, loaded_.units().c_str(),
                view.largestError);
    items.note("view/mean-error/" + view.title);
  }
  if (hover_ && hover_->vertex >= 0) {
    if (hover_->error >= 0) {
      ImGui::Text("vertex %d: error %.3f", hover_->vertex, hover_->error);
    } else {
      ImGui::Text("vertex %d", hover_->vertex);
    }
  }
}

}  // namespace n3dmm
