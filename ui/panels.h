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

// What the file browser was opened for: the explorer UI acts on its result by this, never by its title.
enum class BrowsePurpose { OpenModel, OpenDataset, TrainingData, SaveScreenshot, ExportMesh, ExportWalk, Turntable };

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
  BrowsePurpose browsing = BrowsePurpose::OpenModel;  // of the file browser last opened
  int turntableFrames = 36;
};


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

// Opens the file browser for purpose (its mode, title, file types and suggested name follow from it) in the
// last folder browsed, and remembers the purpose for the result.
void openFileBrowser(PanelContext& context, BrowsePurpose purpose);

void drawModelPanel(PanelContext& context);
void drawLatentPanel(PanelContext& context);
void drawSemanticPanel(PanelContext& context);
void drawDatasetPanel(PanelContext& context);
void drawViewPanel(PanelContext& context);
void drawOperationsPanel(PanelContext& context);
void drawExportPanel(PanelContext& context);
void drawTrainPanel(PanelContext& context);

// Opens a model file into the explorer; on failure the message goes to context.error and the previous
// model stays. Adds successes to the recent files.
bool openModelFrom(PanelContext& context, const std::filesystem::path& path);

}  // namespace n3dmm
