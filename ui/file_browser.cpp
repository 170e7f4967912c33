#include "ui/file_browser.h"

#include <imgui.h>

#include <algorithm>
#include <cctype>
#include <cstring>

#include "ui/item_locator.h"

namespace n3dmm {
namespace {

void copyInto(char* buffer, size_t size, const std::string& text) {
  std::strncpy(buffer, text.c_str(), size - 1);
  buffer[size - 1] = '\0';
}

}  // namespace

void FileBrowser::open(Mode mode, const std::string& title, const std::filesystem::path& startDirectory,
                       std::vector<std::string> extensions, const std::string& suggestedName) {
  mode_ = mode;
  title_ = title;
  extensions_ = std::move(extensions);
  copyInto(name_, sizeof name_, suggestedName);
  std::error_code error;
  std::filesystem::path start = startDirectory;
  if (start.empty() || !std::filesystem::is_directory(start, error)) start = std::filesystem::current_path(error);
  enter(start);
  pendingOpen_ = true;
}

bool FileBrowser::shown(const std::filesystem::directory_entry& entry) const {
  if (extensions_.empty()) return true;
  std::string extension = entry.path().extension().string();
  if (!extension.empty()) extension.erase(0, 1);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return std::find(extensions_.begin(), extensions_.end(), extension) != extensions_.end();
}

void FileBrowser::enter(const std::filesystem::path& directory) {
  std::error_code error;
  std::filesystem::path target = std::filesystem::weakly_canonical(directory, error);
  if (error) target = directory;
  folders_.clear();
  files_.clear();
  selectedFolder_.clear();
  listingError_.clear();
  std::filesystem::directory_iterator it(target, std::filesystem::directory_options::skip_permission_denied, error);
  if (error) {
    listingError_ = "cannot list " + target.string() + ": " + error.message();
  } else {
    directory_ = target;
    for (const auto& entry : it) {
      std::error_code entryError;
      if (entry.is_directory(entryError)) {
        folders_.push_back(entry.path());
      } else if (entry.is_regular_file(entryError) && (mode_ == Mode::ChooseFolder || shown(entry))) {
        files_.push_back(entry.path());
      }
    }
    std::sort(folders_.begin(), folders_.end());
    std::sort(files_.begin(), files_.end());
  }
  copyInto(location_, sizeof location_, directory_.string());
}

std::optional<std::filesystem::path> FileBrowser::draw(ItemLocator& items) {
  const char* title = "Choose##file-browser";
  if (pendingOpen_) {
    ImGui::OpenPopup(title);
    pendingOpen_ = false;
  }
  std::optional<std::filesystem::path> chosen;
  ImGui::SetNextWindowSize(ImVec2(640, 480), ImGuiCond_Appearing);
  if (!ImGui::BeginPopupModal(title, nullptr)) return chosen;
  ImGui::TextUnformatted(title_.c_str());
  ImGui::SetNextItemWidth(-80);
  if (ImGui::InputText("##location", location_, sizeof location_, ImGuiInputTextFlags_EnterReturnsTrue)) {
    enter(location_);
  }
  ImGui::SameLine();
  if (ImGui::Button("Up")) enter(directory_.parent_path());
  if (!listingError_.empty()) ImGui::TextColored(ImVec4(0.9f, 0.3f, 0.3f, 1), "%s", listingError_.c_str());

  ImGui::BeginChild("entries", ImVec2(0, -70), true);
  std::optional<std::filesystem::path> enterFolder;
  for (const auto& folder : folders_) {
    const std::string label = "[dir] " + folder.filename().string();
    // One click picks a folder (for "Use this folder"), a double click opens it.
    if (ImGui::Selectable(label.c_str(), folder == selectedFolder_, ImGuiSelectableFlags_AllowDoubleClick)) {
      if (ImGui::IsMouseDoubleClicked(0)) {
        enterFolder = folder;
      } else if (mode_ == Mode::ChooseFolder) {
        selectedFolder_ = folder == selectedFolder_ ? std::filesystem::path() : folder;
      }
    }
    items.note("browser/dir/" + folder.filename().string());
  }
  for (const auto& file : files_) {
    const std::string name = file.filename().string();
    if (mode_ == Mode::ChooseFolder) {
      ImGui::TextDisabled("      %s", name.c_str());  // what the folder holds, not to be chosen
    } else if (ImGui::Selectable(name.c_str(), name == name_, ImGuiSelectableFlags_AllowDoubleClick)) {
      copyInto(name_, sizeof name_, name);
      if (ImGui::IsMouseDoubleClicked(0)) chosen = file;
    }
    items.note("browser/file/" + name);
  }
  ImGui::EndChild();
  if (enterFolder) enter(*enterFolder);

  const std::filesystem::path folderChoice = selectedFolder_.empty() ? directory_ : selectedFolder_;
  if (mode_ != Mode::ChooseFolder) {
    // A name, or a path typed whole (absolute, or relative to the folder shown).
    ImGui::SetNextItemWidth(-1);
    ImGui::InputTextWithHint("##name", "file name or path", name_, sizeof name_);
    items.note("browser/name");
  } else {
    ImGui::TextDisabled("Folder: %s", folderChoice.string().c_str());
  }
  const char* confirm = mode_ == Mode::SaveFile ? "Save" : mode_ == Mode::ChooseFolder ? "Use this folder" : "Open";
  const bool ready = mode_ == Mode::ChooseFolder || name_[0] != '\0';
  if (!ready) ImGui::BeginDisabled();
  if (ImGui::Button(confirm)) {
    const std::filesystem::path typed = directory_ / name_;  // an absolute name replaces the folder
    std::error_code error;
    if (mode_ == Mode::ChooseFolder) {
      chosen = folderChoice;
    } else if (std::filesystem::is_directory(typed, error)) {
      enter(typed);  // a folder typed as the name is opened, not chosen
      name_[0] = '\0';
    } else {
      chosen = typed.lexically_normal();
    }
  }
  if (!ready) ImGui::EndDisabled();
  items.note("browser/confirm");
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
  if (chosen) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
  return chosen;
}

}  // namespace n3dmm
