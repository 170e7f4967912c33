// Export section: the current mesh (with or without the heatmap's colours and raw errors) as OBJ, PLY or
// glTF, and the current interpolation as a glTF morph-target animation. The files are written by the same
// functions as `n3dmm export` and `n3dmm export-walk`, once the file browser returns a path.
#include <imgui.h>

#include <algorithm>

#include "ui/panels.h"

namespace n3dmm {

void openExportMeshBrowser(PanelContext& context) {
  context.browser.open(FileBrowser::Mode::SaveFile, kExportMeshPurpose, context.settings.lastDirectory,
                       {"obj", "ply", "glb", "gltf"}, "n3dmm-mesh.glb");
}

void openExportWalkBrowser(PanelContext& context) {
  context.browser.open(FileBrowser::Mode::SaveFile, kExportWalkPurpose, context.settings.lastDirectory,
                       {"glb", "gltf"}, "n3dmm-walk.glb");
}

void drawExportPanel(PanelContext& context) {
  Explorer& explorer = context.explorer;
  if (!explorer.hasModel()) return;
  PanelState& state = context.state;
  const bool heatmapShown = explorer.viewsShowHeatmap();
  if (!heatmapShown) state.exportWithHeatmap = false;
  ImGui::BeginDisabled(!heatmapShown);
  ImGui::Checkbox("with the heatmap's colours and errors", &state.exportWithHeatmap);
  ImGui::EndDisabled();
  context.items.note("export/with-heatmap");
  if (ImGui::Button("Export mesh...")) openExportMeshBrowser(context);
  context.items.note("export/mesh");
  ImGui::SameLine();
  ImGui::TextDisabled(".obj .ply .glb .gltf");

  const std::string missing = explorer.interpolationMissing();
  ImGui::BeginDisabled(!missing.empty());
  ImGui::SetNextItemWidth(90);
  ImGui::InputInt("frames", &state.walkSteps);
  state.walkSteps = std::clamp(state.walkSteps, 2, 1000);
  ImGui::SameLine();
  if (ImGui::Button("Export interpolation walk...")) openExportWalkBrowser(context);
  context.items.note("export/walk");
  ImGui::EndDisabled();
  if (!missing.empty()) ImGui::TextDisabled("walk: %s for the interpolation", missing.c_str());
}

}  // namespace n3dmm
