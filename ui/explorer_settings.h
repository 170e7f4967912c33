#pragma once
// What the explorer remembers between runs: window size, side panel width, colour map, recent model files,
// the last folder browsed, the interface scale and named camera views. Stored as "key = value" lines in the
// user's config directory, never the working directory; ImGui keeps its own window layout beside it
// (imgui.ini).
#include <filesystem>
#include <string>
#include <vector>

namespace n3dmm {

// A camera position the user saved by name (View section), recalled from the list or --camera-view.
struct CameraView {
  std::string name;
  float yaw = 0, pitch = 0, distance = 1, fieldOfView = 0.5f;  // radians; distance in model units
  float target[3] = {0, 0, 0};
};

struct ExplorerSettings {
  int windowWidth = 1280;
  int windowHeight = 800;
  float panelWidth = 440.0f;
  std::string colourMap = "viridis";
  std::vector<std::string> recentModels;  // newest first
  std::string lastDirectory;
  float uiScale = 0.0f;  // text and widget scale; 0 follows the monitor's DPI scale
  std::vector<CameraView> cameraViews;

  // Adds the view, or replaces the one of the same name in place. Names are trimmed; an empty name or
  // one with a '|' (the file's separator) throws std::invalid_argument.
  const CameraView& saveCameraView(CameraView view);
  const CameraView* cameraView(const std::string& name) const;  // nullptr when there is none of that name
  void removeCameraView(const std::string& name);

  static constexpr size_t kMaxRecent = 10;

  // Puts path first in the recent list (absolute, without duplicates), keeping at most kMaxRecent.
  void addRecentModel(const std::filesystem::path& path);

  // $N3DMM_CONFIG_DIR if set, else $XDG_CONFIG_HOME/n3dmm, else ~/.config/n3dmm.
  static std::filesystem::path configDirectory();
  // Missing file: defaults. Unknown keys and unreadable values are ignored (a settings file from another
  // version must never stop the explorer from starting).
  static ExplorerSettings load(const std::filesystem::path& file);
  // Creates the directory if needed; writes atomically. Throws std::runtime_error naming the file.
  void save(const std::filesystem::path& file) const;
};

}  // namespace n3dmm
