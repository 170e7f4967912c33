#pragma once
// A file and folder chooser drawn with ImGui (no native dialog: the explorer must run the same under
// Xvfb, on any desktop, and from tests). One instance serves every "Open..." and "Save as..." of the app.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace n3dmm {

class ItemLocator;

class FileBrowser {
 public:
  enum class Mode { OpenFile, ChooseFolder, SaveFile };

  // Opens the chooser on the next draw(). extensions ("n3dmm", "obj") filter the files shown; empty: all.
  void open(Mode mode, const std::string& title, const std::filesystem::path& startDirectory,
            std::vector<std::string> extensions, const std::string& suggestedName = {});
  // Draws the modal while it is open; returns the chosen path once, when the user confirms.
  std::optional<std::filesystem::path> draw(ItemLocator& items);
  const std::filesystem::path& directory() const { return directory_; }

 private:
  void enter(const std::filesystem::path& directory);
  bool shown(const std::filesystem::directory_entry& entry) const;

  Mode mode_ = Mode::OpenFile;
  std::string title_;  // what the chooser is for, shown at its top
  std::filesystem::path directory_;
  std::vector<std::string> extensions_;
  std::vector<std::filesystem::path> folders_, files_;
  std::filesystem::path selectedFolder_;  // ChooseFolder: a subfolder picked with one click
  std::string listingError_;
  char name_[512] = {};
  char location_[1024] = {};
  bool pendingOpen_ = false;
};

}  // namespace n3dmm
