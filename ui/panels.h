#pragma once
// The side panel's sections. Each draws its widgets for this frame, edits the Explorer directly, and
// leaves what needs the window or the file system (open, save, screenshot) as a request for the app.
#include <filesystem>
#include <optional>
#include <string>

#include "ui/explorer.h"
#include "ui/explorer_settings.h"
#include "ui/file_browser.h"
#include "ui/item_locator.h"
#include "ui/training_session.h"

namespace n3dmm {

// How meshes are drawn; the app maps it onto the renderer's style.
struct DisplayStyle {
  bool flatShading = false;
  bool wireframe = false;
};

// PNG frames of the 3D view, the camera going once round the mesh about the vertical axis.
struct TurntableRequest {
  std::filesystem::path folder;
  int frames = 36;
};

// Things a panel asks for that happen outside ImGui; the app handles them after the frame's UI.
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

// Choices the panels remember between frames that are not the explorer's state.
struct PanelState {
  SampleSplit shownSplit = SampleSplit::Bundled;
  float samplingTruncation = 1.0f;
  bool exportWithHeatmap = false;
  Reconstructor exportHeatmapOf = Reconstructor::Network;
  bool exportScaleAutomatic = true;  // glTF in metres, OBJ and PLY in the model's units
  float exportScale = 1.0f;
  bool exportTurntable = false;  // glTF: the mesh on a turntable animation
  float turntableSeconds = 8.0f;
  int walkSteps = 30;
  bool lossLogScale = false;
  char cameraViewName[64] = "front";
  int turntableFrames = 36;
};

// The file browser's purposes whose results the explorer UI acts on.
inline constexpr char kExportMeshPurpose[] = "Export the mesh (.obj, .ply, .glb or .gltf)";
inline constexpr char kExportWalkPurpose[] = "Export the interpolation walk (.glb or .gltf)";
inline constexpr char kTrainDatasetPurpose[] = "Choose the training data folder";
inline constexpr char kTurntablePurpose[] = "Choose a folder for the turntable frames";

struct PanelContext {
  Explorer& explorer;
  ExplorerSettings& settings;
  ItemLocator& items;
  FileBrowser& browser;
  DisplayStyle& display;
  UiRequests& requests;
  PanelState& state;
  TrainingSession& training;
  std::string& error;  // a non-empty message opens the error modal
};

void drawModelPanel(PanelContext& context);
void drawLatentPanel(PanelContext& context);
void drawSemanticPanel(PanelContext& context);
void drawDatasetPanel(PanelContext& context);
void drawViewPanel(PanelContext& context);
void drawOperationsPanel(PanelContext& context);
void drawExportPanel(PanelContext& context);
void drawTrainPanel(PanelContext& context);
void openExportMeshBrowser(PanelContext& context);
void openExportWalkBrowser(PanelContext& context);

// Opens a model file into the explorer; on failure the message goes to context.error and the previous
// model stays. Adds successes to the recent files.
bool openModelFrom(PanelContext& context, const std::filesystem::path& path);

}  // namespace n3dmm
