#pragma once
// What the interface asks of the window around it: the drawing style, and the things that happen outside
// ImGui (screenshots, camera moves, quitting), which the app handles after the frame's UI.
#include <filesystem>
#include <optional>
#include <string>

namespace n3dmm {

// How meshes are drawn; the app maps it onto the renderer's style.
struct DisplayStyle {
  bool flatShading = false;
  bool wireframe = false;
  // Large meshes drawn as a coarser hierarchy level while a slider or the camera is dragged (--drag-triangles).
  bool lighterWhileDragging = true;
};

// PNG frames of the 3D view, the camera going once round the mesh about the vertical axis.
struct TurntableRequest {
  std::filesystem::path folder;
  int frames = 36;
};

struct UiRequests {
  std::optional<std::filesystem::path> screenshot;
  bool frameCamera = false;
  bool resetCamera = false;
  bool quit = false;
  std::optional<std::string> saveCameraView;    // the current camera, under this name
  std::optional<std::string> recallCameraView;  // a saved view's name
  std::optional<float> uiScale;                 // 0: follow the monitor
  std::optional<TurntableRequest> turntable;
};

}  // namespace n3dmm
