// View section: what the viewport shows (shaded, heatmap, side by side), the heatmap's colour map, range
// and source, the drawing style and named camera views.
#include <imgui.h>

#include <algorithm>
#include <optional>
#include <string>

#include "ui/panels.h"

namespace n3dmm {

namespace {

// Named camera positions, kept in the settings between runs: save the current one, go back to one.
void drawCameraViews(PanelContext& context) {
  const bool open = ImGui::TreeNode("Camera views");
  context.items.note("view/camera");
  if (!open) return;
  ImGui::SetNextItemWidth(160);
  ImGui::InputText("##name", context.state.cameraViewName, sizeof context.state.cameraViewName);
  context.items.note("view/camera/name");
  ImGui::SameLine();
  if (ImGui::Button("Save this view")) context.requests.saveCameraView = std::string(context.state.cameraViewName);
  context.items.note("view/camera/save");
  if (context.settings.cameraViews.empty()) ImGui::TextDisabled("no saved views yet");
  std::optional<std::string> removed;
  for (const CameraView& view : context.settings.cameraViews) {
    ImGui::PushID(view.name.c_str());
    if (ImGui::Button("Go")) context.requests.recallCameraView = view.name;
    context.items.note("view/camera/go/" + view.name);
    ImGui::SameLine();
    if (ImGui::Button("Delete")) removed = view.name;
    context.items.note("view/camera/delete/" + view.name);
    ImGui::SameLine();
    ImGui::Text("%s", view.name.c_str());
    ImGui::PopID();
  }
  if (removed) context.settings.removeCameraView(*removed);
  ImGui::TreePop();
}

}  // namespace

void drawViewPanel(PanelContext& context) {
  Explorer& explorer = context.explorer;
  int mode = static_cast<int>(explorer.viewMode());
  const char* modes[] = {"shaded", "heatmap", "side by side"};
  for (int i = 0; i < 3; ++i) {
    if (i) ImGui::SameLine();
    if (ImGui::RadioButton(modes[i], &mode, i)) explorer.setViewMode(static_cast<ViewMode>(i));
    context.items.note(std::string("view/mode/") + viewModeName(static_cast<ViewMode>(i)));
  }
  ImGui::Checkbox("flat shading", &context.display.flatShading);
  ImGui::SameLine();
  ImGui::Checkbox("wireframe", &context.display.wireframe);
  // The buttons on their own line: beside the boxes the last ones fell off a panel of the default width.
  if (ImGui::Button("Frame (F)")) context.requests.frameCamera = true;
  ImGui::SameLine();
  if (ImGui::Button("Reset camera (R)")) context.requests.resetCamera = true;
  context.items.note("view/reset-camera");
  ImGui::SameLine();
  if (ImGui::Button("Screenshot...")) {
    openFileBrowser(context, BrowsePurpose::SaveScreenshot);
  }
  context.items.note("view/screenshot");
  if (ImGui::Button("Turntable...")) {
    openFileBrowser(context, BrowsePurpose::Turntable);
  }
  context.items.note("view/turntable");
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("PNG frames of the 3D view with the camera going once round the mesh");
  }
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100);
  ImGui::InputInt("frames", &context.state.turntableFrames, 12);
  context.state.turntableFrames = std::clamp(context.state.turntableFrames, 2, 3600);
  drawCameraViews(context);

  HeatmapSettings& heatmap = explorer.heatmap();
  bool changed = false;
  if (ImGui::BeginCombo("colour map", colourMapName(heatmap.colourMap))) {
    for (ColourMap map : allColourMaps()) {
      if (ImGui::Selectable(colourMapName(map), map == heatmap.colourMap)) {
        heatmap.colourMap = map;
        context.settings.colourMap = colourMapName(map);
        changed = true;
      }
    }
    ImGui::EndCombo();
  }
  context.items.note("view/colour-map");
  changed |= ImGui::Checkbox("automatic range", &heatmap.automaticRange);
  if (!heatmap.automaticRange) {
    ImGui::SetNextItemWidth(200);
    changed |= ImGui::DragFloatRange2("range (data units)", &heatmap.low, &heatmap.high, 0.01f, 0.0f, 1000.0f,
                                      "%.2f", "%.2f");
  } else {
    const auto [low, high] = explorer.heatmapRange();
    ImGui::SameLine();
    ImGui::TextDisabled("%.2f .. %.2f", low, high);
  }
  int source = static_cast<int>(heatmap.source);
  changed |= ImGui::RadioButton("selected mesh's error", &source, 0);
  ImGui::SameLine();
  changed |= ImGui::RadioButton("mean over the test meshes", &source, 1);
  heatmap.source = static_cast<HeatmapSource>(source);
  if (explorer.viewMode() == ViewMode::Heatmap) {
    int reconstructor = static_cast<int>(heatmap.reconstructor);
    changed |= ImGui::RadioButton("network", &reconstructor, 0);
    ImGui::SameLine();
    changed |= ImGui::RadioButton("PCA", &reconstructor, 1);
    heatmap.reconstructor = static_cast<Reconstructor>(reconstructor);
  }
  if (changed) explorer.heatmapChanged();
  if (heatmap.source == HeatmapSource::TestMean) ImGui::TextDisabled("over %s", explorer.testSetName().c_str());
  // Each view's mean error, so that a reading of the two reconstructions needs no hovering.
  for (const MeshView& view : explorer.views()) {
    if (view.errors.empty()) continue;
    ImGui::Text("%s: mean error %.3f %s, largest %.3f", view.title.c_str(), view.meanError, explorer.units().c_str(),
                view.largestError);
    context.items.note("view/mean-error/" + view.title);
  }
  if (const auto& hover = explorer.hover(); hover && hover->vertex >= 0) {
    if (hover->error >= 0) {
      ImGui::Text("vertex %d: error %.3f", hover->vertex, hover->error);
    } else {
      ImGui::Text("vertex %d", hover->vertex);
    }
  }
}

}  // namespace n3dmm
