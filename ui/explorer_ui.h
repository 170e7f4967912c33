#pragma once
// The explorer's whole ImGui interface for one frame: menu bar, side panel, the file browser, the error
// modal, keyboard shortcuts, and the overlays drawn over the 3D views (titles, colour bar, hovered vertex).
// The side panel's sections are the explorer's parts' own panels, and the window's own sections (the model
// file, display and camera, training). Runs between ImGui::NewFrame() and ImGui::Render(); never calls gl*.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ui/browse_purpose.h"
#include "ui/dataset_loader.h"
#include "ui/explorer.h"
#include "ui/explorer_settings.h"
#include "ui/file_browser.h"
#include "ui/item_locator.h"
#include "ui/training_session.h"
#include "ui/ui_requests.h"

namespace n3dmm {

// A rectangle in ImGui's coordinates (logical pixels, origin top-left).
struct ScreenRect {
  float x = 0, y = 0, width = 0, height = 0;
  bool contains(float px, float py) const { return px >= x && py >= y && px < x + width && py < y + height; }
};

class ExplorerUi {
 public:
  ExplorerUi(Explorer& explorer, ExplorerSettings& settings);

  // Builds this frame's interface; deltaSeconds advances playback.
  void build(float deltaSeconds);
  // Titles, colour bar and hover label over the views (rects as the app laid them out, one per view).
  void drawOverlays(const std::vector<ScreenRect>& viewRects);
  // The part of the window left for the 3D views after the menu bar and the side panel.
  ScreenRect sceneArea() const;
  // The part of the scene the views get: all of it, less a strip on the right for the colour bar when a
  // view shows errors (so the bar and its labels never cover a mesh).
  ScreenRect viewArea() const;

  // A model file dropped on the window or named on the command line: opened like File > Open.
  bool openModel(const std::filesystem::path& path);
  void showError(const std::string& message) { error_ = message; }
  const std::string& pendingError() const { return error_; }
  // A line at the foot of the scene for a few seconds, saying what just happened ("Wrote ...").
  void showNotice(const std::string& message);
  const std::string& notice() const { return notice_; }

  // The window wants to close: true when it may now; during a training run it asks first (stop and save,
  // or keep training) and the quit request follows once the run has saved.
  bool mayClose();
  TrainingSession& training() { return training_; }
  DatasetLoader& datasetLoader() { return datasetLoader_; }
  // How long the window may sleep waiting for input before the next frame: 0 while something moves by
  // itself (interpolation playing), a tenth of a second while a training run reports progress, else half.
  double idlePause() const;

  UiRequests& requests() { return requests_; }
  DisplayStyle& display() { return display_; }
  const ItemLocator& items() const { return items_; }
  bool helpShown() const { return helpShown_; }

 private:
  // The file browser for purpose in the last folder browsed; its result goes where the purpose says.
  void openBrowser(BrowsePurpose purpose);
  void drawMenuBar();
  void drawSidePanel();
  void drawModelSection();   // model_panel.cpp
  void drawSceneControls();  // scene_controls_panel.cpp
  void drawTrainSection();   // train_panel.cpp
  void handleShortcuts();
  void handleBrowserResult();
  void drawErrorModal();
  void drawCloseModal();
  void drawHelpWindow();
  void drawAboutModal();
  // A dataset being read in the background: adopted once read, its error shown, else its progress.
  void followDatasetLoading();

  Explorer& explorer_;
  ExplorerSettings& settings_;
  ItemLocator items_;
  FileBrowser browser_;
  DisplayStyle display_;
  UiRequests requests_;
  BrowsePurpose browsing_ = BrowsePurpose::OpenModel;  // of the file browser last opened
  char cameraViewName_[64] = "front";                  // the name a saved camera view gets
  int turntableFrames_ = 36;
  bool lossLogScale_ = false;  // the Train section's loss curves
  DatasetLoader datasetLoader_;
  TrainingSession training_;
  bool confirmClose_ = false;     // the close question is to be shown
  bool helpShown_ = false;        // F1 or Help > Mouse and keys
  bool aboutRequested_ = false;
  bool quitWhenStopped_ = false;  // the user chose to stop, save and quit
  bool trainingWasActive_ = false;
  bool scrollToTraining_ = false;  // a run just started: bring the Train section to the top
  int anchoredAfterSnapshot_ = 0;
  std::string error_;
  std::string notice_;
  float noticeSecondsLeft_ = 0;
  float menuHeight_ = 0;
};

}  // namespace n3dmm
