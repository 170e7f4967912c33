// The window's controls in the View and heatmap section: the drawing style, framing and resetting the
// camera, screenshots and turntables, and named camera views.
#include <imgui.h>

#include <algorithm>
#include <optional>
#include <string>

#include "ui/explorer_ui.h"

namespace n3dmm {
namespace {

// Named camera positions, kept in the settings between runs: save the current one, go back to one.
void drawCameraViews(char (&name)[64], ExplorerSettings& settings, UiRequests& requests, ItemLocator& items) {
  const bool open = ImGui::TreeNode("Camera views");
  items.note("view/camera");
  if (!open) return;
  ImGui::SetNextItemWidth(160);
  ImGui::InputText("##name", name, sizeof name);
  items.note("view/camera/name");
  ImGui::SameLine();
  if (ImGui::Button("Save this view")) requests.saveCameraView = std::string(name);
  items.note("view/camera/save");
  if (settings.cameraViews.empty()) ImGui::TextDisabled("no saved views yet");
  std::optional<std::string> removed;
  for (const CameraView& view : settings.cameraViews) {
    ImGui::PushID(view.name.c_str());
    if (ImGui::Button("Go")) requests.recallCameraView = view.name;
    items.note("view/camera/go/" + view.name);
    ImGui::SameLine();
    if (ImGui::Button("Delete")) removed = view.name;
    items.note("view/camera/delete/" + view.name);
    ImGui::SameLine();
    ImGui::Text("%s", view.name.c_str());
    ImGui::PopID();
  }
  if (removed) settings.removeCameraView(*removed);
  ImGui::TreePop();
}

}  // namespace

void ExplorerUi::drawSceneControls() {
  ImGui::Checkbox("flat shading", &display_.flatShading);
  ImGui::SameLine();
  ImGui::Checkbox("wireframe", &display_.wireframe);
  ImGui::Checkbox("lighter while dragging", &display_.lighterWhileDragging);
  items_.note("view/lighter-while-dragging");
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("While a slider or the camera is dragged, draw large meshes as a coarser level of the\n"
                      "model's hierarchy, so that the frame keeps up; the full mesh returns on release");
  }
  // The buttons on their own line: beside the boxes the last ones fell off a panel of the default width.
  if (ImGui::Button("Frame (F)")) requests_.frameCamera = true;
  ImGui::SameLine();
  if (ImGui::Button("Reset camera (R)")) requests_.resetCamera = true;
  items_.note("view/reset-camera");
  ImGui::SameLine();
  if (ImGui::Button("Screenshot...")) openBrowser(BrowsePurpose::SaveScreenshot);
  items_.note("view/screenshot");
  if (ImGui::Button("Turntable...")) openBrowser(BrowsePurpose::Turntable);
  items_.note("view/turntable");
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("PNG frames of the 3D view with the camera going once round the mesh");
  }
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100);
  ImGui::InputInt("frames", &turntableFrames_, 12);
  turntableFrames_ = std::clamp(turntableFrames_, 2, 3600);
  drawCameraViews(cameraViewName_, settings_, requests_, items_);
}

}  // namespace n3dmm
