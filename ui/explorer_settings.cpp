#include "ui/explorer_settings.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "model/core/atomic_file.h"

namespace n3dmm {
namespace {

std::string trimmed(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return {};
  const size_t end = text.find_last_not_of(" \t\r");
  return text.substr(begin, end - begin + 1);
}

bool parseInt(const std::string& text, int low, int high, int& out) {
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || value < low || value > high) return false;
  out = static_cast<int>(value);
  return true;
}

}  // namespace

void ExplorerSettings::addRecentModel(const std::filesystem::path& path) {
  std::error_code error;
  std::filesystem::path absolute = std::filesystem::absolute(path, error);
  const std::string entry = (error ? path : absolute.lexically_normal()).string();
  recentModels.erase(std::remove(recentModels.begin(), recentModels.end(), entry), recentModels.end());
  recentModels.insert(recentModels.begin(), entry);
  if (recentModels.size() > kMaxRecent) recentModels.resize(kMaxRecent);
}

std::filesystem::path ExplorerSettings::configDirectory() {
  if (const char* own = std::getenv("N3DMM_CONFIG_DIR"); own && *own) return own;
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg) return std::filesystem::path(xdg) / "n3dmm";
  if (const char* home = std::getenv("HOME"); home && *home) {
    return std::filesystem::path(home) / ".config" / "n3dmm";
  }
  return std::filesystem::temp_directory_path() / "n3dmm-config";
}

ExplorerSettings ExplorerSettings::load(const std::filesystem::path& file) {
  ExplorerSettings settings;
  std::ifstream in(file);
  if (!in) return settings;
  settings.recentModels.clear();
  std::string line;
  while (std::getline(in, line)) {
    const size_t equals = line.find('=');
    if (line.empty() || line[0] == '#' || equals == std::string::npos) continue;
    const std::string key = trimmed(line.substr(0, equals));
    const std::string value = trimmed(line.substr(equals + 1));
    int number = 0;
    if (key == "window_width" && parseInt(value, 320, 16384, number)) {
      settings.windowWidth = number;
    } else if (key == "window_height" && parseInt(value, 240, 16384, number)) {
      settings.windowHeight = number;
    } else if (key == "panel_width" && parseInt(value, 200, 4000, number)) {
      settings.panelWidth = static_cast<float>(number);
    } else if (key == "colour_map" && !value.empty()) {
      settings.colourMap = value;
    } else if (key == "recent_model" && !value.empty() && settings.recentModels.size() < kMaxRecent) {
      settings.recentModels.push_back(value);
    } else if (key == "last_directory") {
      settings.lastDirectory = value;
    }
  }
  return settings;
}

void ExplorerSettings::save(const std::filesystem::path& file) const {
  std::error_code error;
  std::filesystem::create_directories(file.parent_path(), error);
  if (error) {
    throw std::runtime_error(file.parent_path().string() + ": cannot create the settings folder: " +
                             error.message());
  }
  std::ostringstream out;
  out << "# n3dmm explorer settings\n"
      << "window_width = " << windowWidth << "\n"
      << "window_height = " << windowHeight << "\n"
      << "panel_width = " << static_cast<int>(panelWidth) << "\n"
      << "colour_map = " << colourMap << "\n"
      << "last_directory = " << lastDirectory << "\n";
  for (const std::string& recent : recentModels) out << "recent_model = " << recent << "\n";
  const std::string text = out.str();
  writeFileAtomically(file, [&](std::ostream& stream) { stream << text; });
}

}  // namespace n3dmm
