#include "ui/explorer_settings.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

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

bool parseFloat(const std::string& text, float& out) {
  char* end = nullptr;
  const float value = std::strtof(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value)) return false;
  out = value;
  return true;
}

constexpr char kCameraViewSeparator = '|';

// "name | yaw | pitch | distance | field of view | x | y | z"
std::optional<CameraView> parseCameraView(const std::string& text) {
  std::vector<std::string> fields;
  std::istringstream in(text);
  for (std::string field; std::getline(in, field, kCameraViewSeparator);) fields.push_back(trimmed(field));
  if (fields.size() != 8 || fields[0].empty()) return std::nullopt;
  CameraView view;
  view.name = fields[0];
  float* numbers[] = {&view.yaw, &view.pitch, &view.distance, &view.fieldOfView,
                      &view.target[0], &view.target[1], &view.target[2]};
  for (size_t i = 0; i < 7; ++i) {
    if (!parseFloat(fields[i + 1], *numbers[i])) return std::nullopt;
  }
  if (!(view.distance > 0) || !(view.fieldOfView > 0)) return std::nullopt;
  return view;
}

}  // namespace

const CameraView& ExplorerSettings::saveCameraView(CameraView view) {
  view.name = trimmed(view.name);
  if (view.name.empty()) throw std::invalid_argument("a camera view needs a name");
  if (view.name.find(kCameraViewSeparator) != std::string::npos) {
    throw std::invalid_argument("camera view '" + view.name + "': a name cannot contain '|'");
  }
  for (CameraView& existing : cameraViews) {
    if (existing.name == view.name) {
      existing = view;
      return existing;
    }
  }
  return cameraViews.emplace_back(std::move(view));
}

const CameraView* ExplorerSettings::cameraView(const std::string& name) const {
  for (const CameraView& view : cameraViews) {
    if (view.name == name) return &view;
  }
  return nullptr;
}

void ExplorerSettings::removeCameraView(const std::string& name) {
  cameraViews.erase(std::remove_if(cameraViews.begin(), cameraViews.end(),
                                   [&](const CameraView& view) { return view.name == name; }),
                    cameraViews.end());
}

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
    } else if (float scale = 0; key == "ui_scale" && parseFloat(value, scale) && scale >= 0 && scale <= 4) {
      settings.uiScale = scale;
    } else if (key == "camera_view") {
      if (const std::optional<CameraView> view = parseCameraView(value); view && !settings.cameraView(view->name)) {
        settings.cameraViews.push_back(*view);
      }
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
  out << "ui_scale = " << uiScale << "\n";
  for (const std::string& recent : recentModels) out << "recent_model = " << recent << "\n";
  out.precision(9);  // floats back bit for bit
  for (const CameraView& view : cameraViews) {
    out << "camera_view = " << view.name;
    for (float value : {view.yaw, view.pitch, view.distance, view.fieldOfView, view.target[0], view.target[1],
                        view.target[2]}) {
      out << " " << kCameraViewSeparator << " " << value;
    }
    out << "\n";
  }
  const std::string text = out.str();
  writeFileAtomically(file, [&](std::ostream& stream) { stream << text; });
}

}  // namespace n3dmm
