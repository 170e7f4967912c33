// Export section: the current mesh (with or without the heatmap's colours and raw errors) as OBJ, PLY or
// glTF (optionally turning on a turntable), and the current interpolation as a glTF morph-target animation. The files are written by the same
// functions as `n3dmm export` and `n3dmm export-walk`, once the file browser returns a path.
#include <imgui.h>

#include <algorithm>

#include "ui/panels.h"

namespace n3dmm {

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
  if (state.exportWithHeatmap && explorer.viewMode() == ViewMode::SideBySide) {
    // Side by side shows two reconstructions' errors: the user says whose.
    int of = static_cast<int>(state.exportHeatmapOf);
    ImGui::TextUnformatted("of");
    ImGui::SameLine();
    ImGui::RadioButton("the network", &of, static_cast<int>(Reconstructor::Network));
    context.items.note("export/heatmap-of/network");
    ImGui::SameLine();
    ImGui::RadioButton("PCA", &of, static_cast<int>(Reconstructor::Pca));
    context.items.note("export/heatmap-of/pca");
    state.exportHeatmapOf = static_cast<Reconstructor>(of);
  } else if (explorer.viewMode() == ViewMode::Heatmap) {
    state.exportHeatmapOf = explorer.heatmap().reconstructor;  // the one view there is
  }
  ImGui::Checkbox("scale by the format", &state.exportScaleAutomatic);
  context.items.note("export/scale-automatic");
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("glTF is in metres: %s become metres (mm: x 0.001). OBJ and PLY keep the model's units.",
                      explorer.units().c_str());
  }
  if (!state.exportScaleAutomatic) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(110);
    ImGui::InputFloat("x coordinates", &state.exportScale, 0.0f, 0.0f, "%g");
    context.items.note("export/scale");
    if (!(state.exportScale > 0)) state.exportScale = 1.0f;
  }
  ImGui::Checkbox("turntable animation (glTF)", &state.exportTurntable);
  context.items.note("export/turntable");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("The mesh turns once about the vertical axis, looping");
  if (state.exportTurntable) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(110);
    ImGui::InputFloat("s per turn", &state.turntableSeconds, 0.0f, 0.0f, "%g");
    state.turntableSeconds = std::clamp(state.turntableSeconds, 0.1f, 3600.0f);
  }
  if (ImGui::Button("Export mesh...")) openFileBrowser(context, BrowsePurpose::ExportMesh);
  context.items.note("export/mesh");
  ImGui::SameLine();
  ImGui::TextDisabled(".obj .ply .glb .gltf");

  const std::string missing = explorer.interpolationMissing();
  ImGui::BeginDisabled(!missing.empty());
  ImGui::SetNextItemWidth(90);
  ImGui::InputInt("frames", &state.walkSteps);
  state.walkSteps = std::clamp(state.walkSteps, 2, 1000);
  ImGui::SameLine();
  if (ImGui::Button("Export interpolation walk...")) openFileBrowser(context, BrowsePurpose::ExportWalk);
  context.items.note("export/walk");
  ImGui::EndDisabled();
  if (!missing.empty()) ImGui::TextDisabled("walk: %s for the interpolation", missing.c_str());
}

}  // namespace n3dmm
