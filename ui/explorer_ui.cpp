#include "ui/explorer_ui.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace n3dmm {
namespace {

constexpr const char* kErrorPopup = "Error##explorer";
constexpr const char* kClosePopup = "Training in progress##close";
constexpr const char* kAboutPopup = "About n3dmm##about";
constexpr int kHelpKey = 290;  // GLFW_KEY_F1: ImGui's GLFW backend indexes KeysDown by GLFW key codes

// The controls the help window lists: what to do, and how.
constexpr const char* kControls[][2] = {
    {"Rotate the view", "drag with the left button"},
    {"Pan", "drag with the right button, or Shift + left"},
    {"Zoom", "mouse wheel"},
    {"Centre the view on a point", "double-click the mesh"},
    {"Vertex index and error", "hover the mesh"},
    {"Frame the mesh", "F"},
    {"Reset the camera", "R"},
    {"Undo / redo a code change", "Ctrl+Z / Ctrl+Shift+Z or Ctrl+Y"},
    {"Open a model", "File > Open model..., or drop a .n3dmm file on the window"},
    {"Fine slider steps", "Ctrl+click a slider to type a value"},
    {"This help", "F1"},
    {"Quit", "Ctrl+Q"},
};

// Up to about five round tick values covering [low, high].
std::vector<float> niceTicks(float low, float high) {
  std::vector<float> ticks;
  const float span = high - low;
  if (!(span > 0)) return {low};
  const float rough = span / 4.0f;
  const float magnitude = std::pow(10.0f, std::floor(std::log10(rough)));
  float step = magnitude;
  for (float factor : {1.0f, 2.0f, 2.5f, 5.0f, 10.0f}) {
    if (factor * magnitude >= rough) {
      step = factor * magnitude;
      break;
    }
  }
  for (float tick = std::ceil(low / step) * step; tick <= high + 1e-6f * span; tick += step) ticks.push_back(tick);
  return ticks;
}

// Room for the colour bar, its tick labels and units, at the scene's right edge.
float colourBarStrip() { return ImGui::CalcTextSize("0.000 mm").x + 60.0f; }

ImU32 packed(const std::array<float, 3>& rgb) {
  return ImGui::ColorConvertFloat4ToU32(ImVec4(rgb[0], rgb[1], rgb[2], 1.0f));
}

// A vertical colour bar at the right edge of the scene, ticks and units on its left.
void drawColourBar(ImDrawList* draw, const ScreenRect& scene, const ViewSet& views, const std::string& units,
                   ImU32 text, ItemLocator& items) {
  const float height = std::min(260.0f, scene.height * 0.5f), width = 18.0f;
  const float x1 = scene.x + scene.width - 24.0f, x0 = x1 - width;
  const float y0 = scene.y + 0.5f * (scene.height - height), y1 = y0 + height;
  const ColourMap map = views.heatmap().colourMap;
  constexpr int kSegments = 48;
  for (int s = 0; s < kSegments; ++s) {
    const float t0 = static_cast<float>(s) / kSegments, t1 = static_cast<float>(s + 1) / kSegments;
    const ImU32 top = packed(colourAt(map, 1.0f - t0)), bottom = packed(colourAt(map, 1.0f - t1));
    draw->AddRectFilledMultiColor(ImVec2(x0, y0 + t0 * height), ImVec2(x1, y0 + t1 * height), top, top, bottom,
                                  bottom);
  }
  draw->AddRect(ImVec2(x0, y0), ImVec2(x1, y1), text);
  const auto [low, high] = views.heatmapRange();
  float labelsLeft = x0;
  for (float tick : niceTicks(low, high)) {
    const float y = y1 - (tick - low) / (high - low) * height;
    draw->AddLine(ImVec2(x0 - 5, y), ImVec2(x0, y), text);
    char label[32];
    std::snprintf(label, sizeof label, "%.3g", tick);
    const ImVec2 size = ImGui::CalcTextSize(label);
    draw->AddText(ImVec2(x0 - 8 - size.x, y - 0.5f * size.y), text, label);
    labelsLeft = std::min(labelsLeft, x0 - 8 - size.x);
  }
  // A fixed range can end below the largest error shown: a triangle over the bar says so, with the value.
  const float largest = views.largestErrorShown();
  const bool overRange = largest > high * (1.0f + 1e-6f);
  if (overRange) {
    draw->AddTriangleFilled(ImVec2(x0, y0 - 3), ImVec2(x1, y0 - 3), ImVec2(0.5f * (x0 + x1), y0 - 12),
                            packed(colourAt(map, 1.0f)));
    char over[48];
    std::snprintf(over, sizeof over, "max %.3g", largest);
    const ImVec2 size = ImGui::CalcTextSize(over);
    draw->AddText(ImVec2(x0 - 8 - size.x, y0 - 12 - 0.5f * size.y), text, over);
    labelsLeft = std::min(labelsLeft, x0 - 8 - size.x);
    items.noteRect("view/over-range", ItemRect{ImVec2(x0, y0 - 12), ImVec2(x1, y0 - 3)});
  }
  const ImVec2 unitSize = ImGui::CalcTextSize(units.c_str());
  const float unitTop = y0 - unitSize.y - (overRange ? 20 : 6);
  draw->AddText(ImVec2(x1 - unitSize.x, unitTop), text, units.c_str());
  items.noteRect("view/colour-bar",
                 ItemRect{ImVec2(std::min(labelsLeft, x1 - unitSize.x), unitTop), ImVec2(x1, y1 + 8)});
}

}  // namespace

ExplorerUi::ExplorerUi(Explorer& explorer, ExplorerSettings& settings) : explorer_(explorer), settings_(settings) {
  HeatmapSettings& heatmap = explorer_.viewSet().heatmap();
  try {
    heatmap.colourMap = parseColourMap(settings_.colourMap);
  } catch (const std::exception&) {
    settings_.colourMap = colourMapName(heatmap.colourMap);
  }
}

bool ExplorerUi::openModel(const std::filesystem::path& path) {
  try {
    explorer_.openModel(path);
  } catch (const std::exception& error) {
    error_ = "Could not open " + path.string() + ":\n" + error.what();
    return false;
  }
  settings_.addRecentModel(path);
  settings_.lastDirectory = path.parent_path().string();
  requests_.frameCamera = true;
  return true;
}

void ExplorerUi::openBrowser(BrowsePurpose purpose) {
  openFileBrowser(browser_, purpose, settings_.lastDirectory);
  browsing_ = purpose;
}

ScreenRect ExplorerUi::sceneArea() const {
  const ImGuiIO& io = ImGui::GetIO();
  const float left = std::min(settings_.panelWidth, io.DisplaySize.x * 0.6f);
  return ScreenRect{left, menuHeight_, std::max(1.0f, io.DisplaySize.x - left),
                    std::max(1.0f, io.DisplaySize.y - menuHeight_)};
}

ScreenRect ExplorerUi::viewArea() const {
  ScreenRect area = sceneArea();
  const std::vector<MeshView>& views = explorer_.viewSet().views();
  const bool anyErrors = std::any_of(views.begin(), views.end(), [](const MeshView& v) { return !v.errors.empty(); });
  if (anyErrors) area.width = std::max(1.0f, area.width - colourBarStrip());
  return area;
}

void ExplorerUi::build(float deltaSeconds) {
  items_.beginFrame();
  requests_ = UiRequests{};
  // The run's news, once per frame: snapshots reach the views of this frame.
  training_.update(explorer_, settings_);
  if (training_.active() && !trainingWasActive_) {
    scrollToTraining_ = true;
    anchoredAfterSnapshot_ = 0;
  }
  trainingWasActive_ = training_.active();
  if (quitWhenStopped_ && !training_.active()) requests_.quit = true;
  handleShortcuts();
  drawMenuBar();
  drawSidePanel();
  handleBrowserResult();
  followDatasetLoading();
  drawErrorModal();
  drawCloseModal();
  drawHelpWindow();
  drawAboutModal();
  explorer_.operations().advanceInterpolation(deltaSeconds);
  noticeSecondsLeft_ -= deltaSeconds;
  if (noticeSecondsLeft_ <= 0) notice_.clear();
}

void ExplorerUi::showNotice(const std::string& message) {
  constexpr float kNoticeSeconds = 6.0f;
  notice_ = message;
  noticeSecondsLeft_ = kNoticeSeconds;
}

void ExplorerUi::handleShortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  const bool z = ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Z), false);
  const bool y = ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Y), false);
  if (io.KeyCtrl && z && !io.KeyShift) explorer_.latent().undo();
  if (io.KeyCtrl && ((z && io.KeyShift) || y)) explorer_.latent().redo();
  // Quitting goes the way closing the window does, which asks first while a training run goes on.
  if (io.KeyCtrl && ImGui::IsKeyPressed('Q', false)) requests_.quit = true;
  if (ImGui::IsKeyPressed(kHelpKey, false)) helpShown_ = !helpShown_;
  if (io.WantCaptureKeyboard || io.KeyCtrl) return;
  if (ImGui::IsKeyPressed('F', false)) requests_.frameCamera = true;
  if (ImGui::IsKeyPressed('R', false)) requests_.resetCamera = true;
}

void ExplorerUi::drawMenuBar() {
  if (!ImGui::BeginMainMenuBar()) return;
  menuHeight_ = ImGui::GetWindowSize().y;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("Open model...")) openBrowser(BrowsePurpose::OpenModel);
    if (ImGui::BeginMenu("Open recent", !settings_.recentModels.empty())) {
      const std::vector<std::string> recent = settings_.recentModels;
      for (const std::string& path : recent) {
        if (ImGui::MenuItem(path.c_str())) openModel(path);
      }
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Open dataset...", nullptr, false, explorer_.hasModel())) {
      openBrowser(BrowsePurpose::OpenDataset);
    }
    if (ImGui::MenuItem("Export mesh...", nullptr, false, explorer_.hasModel())) {
      openBrowser(BrowsePurpose::ExportMesh);
    }
    if (ImGui::MenuItem("Export interpolation walk...", nullptr, false,
                        explorer_.hasModel() && explorer_.operations().interpolationMissing().empty())) {
      openBrowser(BrowsePurpose::ExportWalk);
    }
    if (ImGui::MenuItem("Screenshot...")) openBrowser(BrowsePurpose::SaveScreenshot);
    ImGui::Separator();
    if (ImGui::MenuItem("Quit", "Ctrl+Q")) requests_.quit = true;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    LatentEditor& latent = explorer_.latent();
    if (ImGui::MenuItem("Undo", "Ctrl+Z", false, latent.canUndo())) latent.undo();
    if (ImGui::MenuItem("Redo", "Ctrl+Shift+Z", false, latent.canRedo())) latent.redo();
    if (ImGui::MenuItem("Copy latent code", nullptr, false, explorer_.hasModel())) {
      ImGui::SetClipboardText(latent.codeText().c_str());
    }
    ImGui::EndMenu();
  }
  const bool viewMenu = ImGui::BeginMenu("View");
  items_.note("menu/view");
  if (viewMenu) {
    ViewSet& views = explorer_.viewSet();
    for (ViewMode mode : {ViewMode::Shaded, ViewMode::Heatmap, ViewMode::SideBySide}) {
      if (ImGui::MenuItem(viewModeName(mode), nullptr, views.viewMode() == mode)) views.setViewMode(mode);
    }
    ImGui::Separator();
    if (ImGui::MenuItem("Frame the mesh", "F")) requests_.frameCamera = true;
    if (ImGui::MenuItem("Reset the camera", "R")) requests_.resetCamera = true;
    const bool scaleMenu = ImGui::BeginMenu("Interface scale");
    items_.note("menu/view/scale");
    if (scaleMenu) {
      if (ImGui::MenuItem("Follow the monitor", nullptr, settings_.uiScale == 0.0f)) requests_.uiScale = 0.0f;
      items_.note("menu/view/scale/monitor");
      for (float scale : {1.0f, 1.25f, 1.5f, 1.75f, 2.0f, 2.5f, 3.0f}) {
        const std::string percent = std::to_string(static_cast<int>(scale * 100.0f + 0.5f));
        if (ImGui::MenuItem((percent + " %").c_str(), nullptr, settings_.uiScale == scale)) requests_.uiScale = scale;
        items_.note("menu/view/scale/" + percent);
      }
      ImGui::EndMenu();
    }
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    if (ImGui::MenuItem("Mouse and keys", "F1", helpShown_)) helpShown_ = !helpShown_;
    if (ImGui::MenuItem("About n3dmm")) aboutRequested_ = true;
    ImGui::EndMenu();
  }
  if (explorer_.hasModel()) {
    ImGui::TextDisabled("   %s   decode %.2f ms", explorer_.modelName().c_str(),
                        explorer_.viewSet().lastDecodeMilliseconds());
  }
  ImGui::EndMainMenuBar();
}

void ExplorerUi::drawSidePanel() {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(0, menuHeight_));
  ImGui::SetNextWindowSize(ImVec2(std::min(settings_.panelWidth, io.DisplaySize.x * 0.6f),
                                  std::max(1.0f, io.DisplaySize.y - menuHeight_)));
  ImGui::SetNextWindowSizeConstraints(ImVec2(220, 0), ImVec2(io.DisplaySize.x * 0.6f, 1e9f));
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse |
                                 ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoBringToFrontOnFocus;
  if (ImGui::Begin("Explorer", nullptr, flags)) {
    // Remember a width the user dragged, for the next frame's layout and the next run.
    settings_.panelWidth = ImGui::GetWindowWidth();
    if (ImGui::IsWindowHovered(ImGuiHoveredFlags_ChildWindows) && ImGui::GetIO().MouseWheel != 0) {
      scrollToTraining_ = false;
    }
    // The parts' sections ask for file dialogs by purpose; the browser opens once they are drawn.
    std::optional<BrowsePurpose> browse;
    if (ImGui::CollapsingHeader("Model", ImGuiTreeNodeFlags_DefaultOpen)) drawModelSection();
    if (ImGui::CollapsingHeader("View and heatmap", ImGuiTreeNodeFlags_DefaultOpen)) {
      explorer_.viewSet().buildModeUI(items_);
      drawSceneControls();
      explorer_.viewSet().buildHeatmapUI(items_, settings_);
    }
    if (ImGui::CollapsingHeader("Latent", ImGuiTreeNodeFlags_DefaultOpen) && explorer_.hasModel()) {
      explorer_.latent().buildUI(items_, error_);
    }
    if (ImGui::CollapsingHeader("Attributes") && explorer_.hasModel()) explorer_.semantic().buildUI(items_);
    if (ImGui::CollapsingHeader("Dataset", ImGuiTreeNodeFlags_DefaultOpen) && explorer_.hasModel()) {
      explorer_.samples().buildUI(items_, explorer_.operations(), browse, error_);
    }
    if (ImGui::CollapsingHeader("Operations", ImGuiTreeNodeFlags_DefaultOpen) && explorer_.hasModel()) {
      explorer_.operations().buildUI(items_, error_);
    }
    if (ImGui::CollapsingHeader("Export", ImGuiTreeNodeFlags_DefaultOpen) && explorer_.hasModel()) {
      explorer_.exporter().buildUI(items_, browse);
    }
    if (browse) openBrowser(*browse);
    // Open by itself while a run goes on, and scrolled into view when one starts, so its progress shows.
    if (training_.active()) ImGui::SetNextItemOpen(true, ImGuiCond_Once);
    const bool trainOpen = ImGui::CollapsingHeader("Train");
    items_.note("train/header");
    if (scrollToTraining_ && trainOpen) {
      // Held until the first snapshot's curves are laid out (a scroll is clamped to the content there
      // is, and the section grows with its curves), unless the user scrolls the panel.
      ImGui::SetScrollHereY(0.0f);
      if (training_.latestSnapshot() || !training_.active()) scrollToTraining_ = ++anchoredAfterSnapshot_ < 3;
    }
    if (trainOpen) drawTrainSection();
  }
  ImGui::End();
}

void ExplorerUi::handleBrowserResult() {
  const std::optional<std::filesystem::path> chosen = browser_.draw(items_);
  if (!chosen) return;
  settings_.lastDirectory = browser_.directory().string();
  switch (browsing_) {
    case BrowsePurpose::OpenModel: openModel(*chosen); break;
    case BrowsePurpose::OpenDataset: {
      if (datasetLoader_.busy()) {
        error_ = "Still opening the dataset " + datasetLoader_.source().directory.string() +
                 "; wait or cancel it first";
        break;
      }
      DatasetSource source;
      source.directory = *chosen;
      datasetLoader_.start(source);
      break;
    }
    case BrowsePurpose::TrainingData: training_.form().datasetFolder = chosen->string(); break;
    case BrowsePurpose::SaveScreenshot: requests_.screenshot = *chosen; break;
    case BrowsePurpose::Turntable: requests_.turntable = TurntableRequest{*chosen, turntableFrames_}; break;
    case BrowsePurpose::ExportMesh:
    case BrowsePurpose::ExportWalk:
      try {
        if (browsing_ == BrowsePurpose::ExportMesh) {
          explorer_.exporter().exportChosenMesh(*chosen);
        } else {
          explorer_.exporter().exportChosenWalk(*chosen);
        }
        showNotice("Wrote " + chosen->string());
      } catch (const std::exception& error) {
        error_ = "Could not export " + chosen->string() + ":\n" + error.what();
      }
      break;
  }
}

void ExplorerUi::drawErrorModal() {
  if (!error_.empty() && !ImGui::IsPopupOpen(kErrorPopup)) ImGui::OpenPopup(kErrorPopup);
  if (!ImGui::BeginPopupModal(kErrorPopup, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::PushTextWrapPos(520);
  ImGui::TextUnformatted(error_.c_str());
  ImGui::PopTextWrapPos();
  if (ImGui::Button("OK")) {
    error_.clear();
    ImGui::CloseCurrentPopup();
  }
  items_.note("error/ok");
  ImGui::EndPopup();
}

double ExplorerUi::idlePause() const {
  if (explorer_.operations().interpolation().playing) return 0;
  return training_.active() || datasetLoader_.busy() ? 0.1 : 0.5;
}

void ExplorerUi::followDatasetLoading() {
  if (!datasetLoader_.busy()) return;
  const std::string folder = datasetLoader_.source().directory.string();
  try {
    if (std::optional<Dataset> dataset = datasetLoader_.take()) {
      explorer_.adoptDataset(std::move(*dataset), folder);
      showNotice("Opened the dataset " + folder);
    } else if (!datasetLoader_.busy()) {
      showNotice("Stopped opening the dataset " + folder);
    }
  } catch (const std::exception& error) {
    error_ = "Could not open the dataset " + folder + ":\n" + error.what();
  }
  if (!datasetLoader_.busy()) return;
  // A small window over the scene: the rest of the interface stays usable meanwhile.
  const ScreenRect scene = sceneArea();
  ImGui::SetNextWindowPos(ImVec2(scene.x + 0.5f * scene.width, scene.y + 0.5f * scene.height), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings;
  if (ImGui::Begin("Opening a dataset", nullptr, flags)) {
    ImGui::Text("Reading %s", folder.c_str());
    const std::string reading = datasetLoader_.reading();
    const double fraction = datasetLoader_.fraction();
    const std::string label = std::to_string(static_cast<int>(100.0 * fraction)) + " %" +
                              (reading.empty() ? std::string() : "  " + reading);
    ImGui::ProgressBar(static_cast<float>(fraction), ImVec2(360.0f * ImGui::GetFontSize() / 13.0f, 0.0f),
                       label.c_str());
    items_.note("dataset/loading");
    if (ImGui::Button("Cancel")) datasetLoader_.cancel();
    items_.note("dataset/loading/cancel");
  }
  ImGui::End();
}

bool ExplorerUi::mayClose() {
  if (!training_.active()) return true;
  confirmClose_ = true;
  return false;
}

void ExplorerUi::drawCloseModal() {
  if (confirmClose_ && !ImGui::IsPopupOpen(kClosePopup)) ImGui::OpenPopup(kClosePopup);
  if (!ImGui::BeginPopupModal(kClosePopup, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::PushTextWrapPos(520);
  if (quitWhenStopped_) {
    ImGui::Text("Stopping the run and saving %s ...", training_.runningRequest().output.string().c_str());
  } else {
    ImGui::TextWrapped("A training run is in progress. Stop it and save it to %s before quitting?",
                       training_.runningRequest().output.string().c_str());
    if (ImGui::Button("Stop, save and quit")) {
      quitWhenStopped_ = true;
      training_.stop();
    }
    items_.note("close/stop-and-quit");
    ImGui::SameLine();
    if (ImGui::Button("Keep training")) {
      confirmClose_ = false;
      ImGui::CloseCurrentPopup();
    }
    items_.note("close/keep");
  }
  ImGui::PopTextWrapPos();
  if (!training_.active()) {
    confirmClose_ = false;
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

void ExplorerUi::drawHelpWindow() {
  if (!helpShown_) return;
  const ScreenRect scene = sceneArea();
  ImGui::SetNextWindowPos(ImVec2(scene.x + 0.5f * scene.width, scene.y + 0.5f * scene.height), ImGuiCond_Appearing,
                          ImVec2(0.5f, 0.5f));
  const ImGuiWindowFlags flags = ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse;
  if (ImGui::Begin("Mouse and keys (F1)", &helpShown_, flags)) {
    if (ImGui::BeginTable("controls", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
      for (const auto& [what, how] : kControls) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(what);
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(how);
      }
      ImGui::EndTable();
    }
    items_.note("help/table");
  }
  ImGui::End();
}

void ExplorerUi::drawAboutModal() {
  if (aboutRequested_) {
    ImGui::OpenPopup(kAboutPopup);
    aboutRequested_ = false;
  }
  if (!ImGui::BeginPopupModal(kAboutPopup, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("n3dmm %s", N3DMM_VERSION);
  ImGui::PushTextWrapPos(460);
  ImGui::TextUnformatted("An explorer for Neural 3D Morphable Models: spiral-convolution mesh autoencoders and mesh "
                         "WGANs (Bouritsas et al., ICCV 2019), trained and decoded on the CPU in real time.");
  ImGui::TextUnformatted("Built on LibTorch, Dear ImGui, GLFW, OpenMesh and tinygltf.");
  ImGui::PopTextWrapPos();
  if (ImGui::Button("Close")) ImGui::CloseCurrentPopup();
  items_.note("about/close");
  ImGui::EndPopup();
}

void ExplorerUi::drawOverlays(const std::vector<ScreenRect>& viewRects) {
  ImDrawList* draw = ImGui::GetBackgroundDrawList();
  ViewSet& viewSet = explorer_.viewSet();
  const std::vector<MeshView>& views = viewSet.views();
  const ImU32 text = IM_COL32(25, 28, 36, 255);
  for (size_t i = 0; i < views.size() && i < viewRects.size(); ++i) {
    if (views.size() > 1 || !views[i].errors.empty()) {
      // Wrapped to the view's width so that neighbouring titles never run into each other.
      const ImVec2 at(viewRects[i].x + 10, viewRects[i].y + 8);
      const float wrap = std::max(40.0f, viewRects[i].width - 20);
      draw->AddText(ImGui::GetFont(), ImGui::GetFontSize(), at, text, views[i].title.c_str(), nullptr, wrap);
      const ImVec2 size = ImGui::CalcTextSize(views[i].title.c_str(), nullptr, false, wrap);
      items_.noteRect("view/title/" + std::to_string(i), ItemRect{at, ImVec2(at.x + size.x, at.y + size.y)});
    }
  }
  const bool anyErrors = std::any_of(views.begin(), views.end(), [](const MeshView& v) { return !v.errors.empty(); });
  if (anyErrors && !viewRects.empty()) drawColourBar(draw, sceneArea(), viewSet, explorer_.units(), text, items_);
  if (!notice_.empty()) {
    const ScreenRect scene = sceneArea();
    const ImVec2 size = ImGui::CalcTextSize(notice_.c_str());
    const ImVec2 at(scene.x + 12, scene.y + scene.height - size.y - 16);
    draw->AddRectFilled(ImVec2(at.x - 6, at.y - 4), ImVec2(at.x + size.x + 6, at.y + size.y + 4),
                        IM_COL32(255, 255, 255, 215), 4.0f);
    draw->AddText(at, text, notice_.c_str());
  }
  const auto& hover = viewSet.hover();
  if (hover && hover->vertex >= 0 && !ImGui::GetIO().WantCaptureMouse) {
    char label[96];
    if (hover->error >= 0) {
      std::snprintf(label, sizeof label, "vertex %d\nerror %.3f %s", hover->vertex, hover->error,
                    explorer_.units().c_str());
    } else {
      std::snprintf(label, sizeof label, "vertex %d", hover->vertex);
    }
    ImGui::SetTooltip("%s", label);
  }
}

}  // namespace n3dmm
