#pragma once
// What the explorer remembers between runs: window size, side panel width, colour map, recent model files
// and the last folder browsed. Stored as "key = value" lines in the user's config directory, never the
// working directory; ImGui keeps its own window layout beside it (imgui.ini).
#include <filesystem>
#include <string>
#include <vector>

namespace n3dmm {

struct ExplorerSettings {
  int windowWidth = 1280;
  int windowHeight = 800;
  float panelWidth = 440.0f;
  std::string colourMap = "viridis";
  std::vector<std::string> recentModels;  // newest first
  std::string lastDirectory;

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
