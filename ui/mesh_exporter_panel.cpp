// Export section: the current mesh (with or without the heatmap's colours and raw errors) as OBJ, PLY or
// glTF (optionally turning on a turntable), and the current interpolation as a glTF morph-target
// animation. The files are written by the same functions as `n3dmm export` and `n3dmm export-walk`, once
// the file browser returns a path.
#include <imgui.h>

#include <algorithm>

#include "ui/item_locator.h"
#include "ui/mesh_exporter.h"

namespace n3dmm {

void MeshExporter::buildUI(ItemLocator& items, std::optional<BrowsePurpose>& browse) {
  const bool heatmapShown = views_.showsHeatmap();
  if (!heatmapShown) withHeatmap_ = false;
  ImGui::BeginDisabled(!heatmapShown);
  ImGui::Checkbox("with the heatmap's colours and errors", &withHeatmap_);
  ImGui::EndDisabled();
  items.note("export/with-heatmap");
  if (withHeatmap_ && views_.viewMode() == ViewMode::SideBySide) {
    // Side by side shows two reconstructions' errors: the user says whose.
    int of = static_cast<int>(heatmapOf_);
    ImGui::TextUnformatted("of");
    ImGui::SameLine();
    ImGui::RadioButton("the network", &of, static_cast<int>(Reconstructor::Network));
    items.note("export/heatmap-of/network");
    ImGui::SameLine();
    ImGui::RadioButton("PCA", &of, static_cast<int>(Reconstructor::Pca));
    items.note("export/heatmap-of/pca");
    heatmapOf_ = static_cast<Reconstructor>(of);
  } else if (views_.viewMode() == ViewMode::Heatmap) {
    heatmapOf_ = views_.heatmap().reconstructor;  // the one view there is
  }
  ImGui::Checkbox("scale by the format", &scaleAutomatic_);
  items.note("export/scale-automatic");
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("glTF is in metres: %s become metres (mm: x 0.001). OBJ and PLY keep the model's units.",
                      loaded_.units().c_str());
  }
  if (!scaleAutomatic_) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(110);
    ImGui::InputFloat("x coordinates", &scale_, 0.0f, 0.0f, "%g");
    items.note("export/scale");
    if (!(scale_ > 0)) scale_ = 1.0f;
  }
  ImGui::Checkbox("turntable animation (glTF)", &turntable_);
  items.note("export/turntable");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("The mesh turns once about the vertical axis, looping");
  if (turntable_) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(110);
    ImGui::InputFloat("s per turn", &turntableSeconds_, 0.0f, 0.0f, "%g");
    turntableSeconds_ = std::clamp(turntableSeconds_, 0.1f, 3600.0f);
  }
  if (ImGui::Button("Export mesh...")) browse = BrowsePurpose::ExportMesh;
  items.note("export/mesh");
  ImGui::SameLine();
  ImGui::TextDisabled(".obj .ply .glb .gltf");

  const std::string missing = operations_.interpolationMissing();
  ImGui::BeginDisabled(!missing.empty());
  ImGui::SetNextItemWidth(90);
  ImGui::InputInt("frames", &walkSteps_);
  walkSteps_ = std::clamp(walkSteps_, 2, 1000);
  ImGui::SameLine();
  if (ImGui::Button("Export interpolation walk...")) browse = BrowsePurpose::ExportWalk;
  items.note("export/walk");
  ImGui::EndDisabled();
  if (!missing.empty()) ImGui::TextDisabled("walk: %s for the interpolation", missing.c_str());
}

}  // namespace n3dmm
