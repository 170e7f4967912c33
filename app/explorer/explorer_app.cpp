#include "app/explorer/explorer_app.h"

#include <epoxy/gl.h>
#include <imgui.h>
#include <unistd.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <utility>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "model/core/installed_files.h"
#include "model/geometry/mesh_hierarchy.h"
#include "model/geometry/ray_pick.h"
#include "model/nn/cpu_parallel.h"
#include "renderer/offscreen_target.h"

namespace n3dmm {
namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct Summary {
  double mean = 0, p95 = 0, max = 0;
};

Summary summarise(std::vector<double> values) {
  Summary summary;
  if (values.empty()) return summary;
  std::sort(values.begin(), values.end());
  summary.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  summary.p95 = values[std::min(values.size() - 1, static_cast<size_t>(std::ceil(0.95 * values.size())) - 1)];
  summary.max = values.back();
  return summary;
}

}  // namespace

std::filesystem::path defaultModelPath() {
  return installedDataFile("default-face-model.n3dmm",
                           std::filesystem::path(N3DMM_RESOURCE_DIR) / "default-face-model.n3dmm");
}

ExplorerApp::ExplorerApp(const ExplorerOptions& options) : options_(options) {
  // The window's thread decodes: on every core (torch's default would be half of them).
  useThreadsOnThisThread(0);
  settingsFile_ = ExplorerSettings::configDirectory() / "explorer-settings.txt";
  settings_ = ExplorerSettings::load(settingsFile_);
  const int width = options.width > 0 ? options.width : settings_.windowWidth;
  const int height = options.height > 0 ? options.height : settings_.windowHeight;
  window_ = std::make_unique<AppWindow>(width, height, "n3dmm explorer", !options.scripted(), options.msaa);
  if (options.benchFrames > 0) window_->setVsync(false);  // measure the work, not the display's rate
  if (!options.scripted()) {
    imguiIniPath_ = (ExplorerSettings::configDirectory() / "imgui.ini").string();
    ImGui::GetIO().IniFilename = imguiIniPath_.c_str();
  }
  renderer_ = std::make_unique<SceneRenderer>();
  if (!options.colourMap.empty()) settings_.colourMap = colourMapName(parseColourMap(options.colourMap));
  ui_ = std::make_unique<ExplorerUi>(explorer_, settings_);
  applyUiScale(options.uiScale > 0 ? options.uiScale : settings_.uiScale);
  if (!options.cameraView.empty()) {
    if (!settings_.cameraView(options.cameraView)) {
      throw std::runtime_error("--camera-view: no saved camera view named '" + options.cameraView + "'");
    }
    pendingCameraView_ = options.cameraView;
  }

  // Scripted runs fail loudly; interactive ones keep the window and show what went wrong.
  auto attempt = [&](const auto& step) {
    try {
      step();
    } catch (const std::exception& error) {
      if (options.scripted()) throw;
      ui_->showError(error.what());
    }
  };
  const std::filesystem::path model = options.model.empty() ? defaultModelPath() : std::filesystem::path(options.model);
  attempt([&] {
    explorer_.openModel(model);
    if (options.scripted()) {
      std::cout << "model " << model.string() << "\n";  // which file a scripted run shows (an installed one?)
    } else {
      settings_.addRecentModel(model);
    }
  });
  if (explorer_.hasModel()) {
    attempt([&] {
      if (!options.dataset.empty()) {
        DatasetSource source;
        source.directory = options.dataset;
        explorer_.openDataset(source);
      }
    });
    attempt([&] {
      if (!options.view.empty()) explorer_.viewSet().setViewMode(parseViewMode(options.view));
      if (!options.sample.empty()) explorer_.samples().select(parseSampleRef(options.sample));
      if (!options.code.empty()) explorer_.latent().setCodeText(options.code);
    });
  } else if (options.scripted()) {
    throw std::runtime_error("no model to show");
  }
}

ExplorerApp::~ExplorerApp() {
  if (options_.scripted()) return;
  try {
    const glm::ivec2 size = window_->windowSize();
    settings_.windowWidth = size.x;
    settings_.windowHeight = size.y;
    settings_.save(settingsFile_);
  } catch (const std::exception& error) {
    std::cerr << "n3dmm-explorer: could not save the settings: " << error.what() << "\n";
  }
}

void ExplorerApp::applyInjectedInput() {
  if (!injected_) return;
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = ImVec2(injected_->x, injected_->y);
  io.MouseDown[0] = injected_->left;
  io.MouseDown[1] = injected_->right;
  io.MouseWheel = injected_->wheel;
  injected_->wheel = 0;
  if (injectedKeyDown_ != 0) io.KeysDown[injectedKeyDown_] = false;
  injectedKeyDown_ = injected_->key;
  if (injectedKeyDown_ != 0) io.KeysDown[injectedKeyDown_] = true;
  io.KeyCtrl = injected_->ctrl;
}

void ExplorerApp::frame(double deltaSeconds) {
  const auto start = Clock::now();
  window_->makeCurrent();
  window_->beginFrame();
  applyInjectedInput();
  // The pointer is hidden from the frame a screenshot is taken in, so that it shows no hover highlight
  // or tooltip where the dialog's Save button was.
  const std::optional<std::filesystem::path> screenshotPath = std::exchange(pendingScreenshot_, std::nullopt);
  if (screenshotPath) ImGui::GetIO().MousePos = ImVec2(-FLT_MAX, -FLT_MAX);
  ImGui::NewFrame();
  // Panels may ask for the views first (the decode timing they show), so the frame's decode counts from
  // here on.
  ViewSet& views = explorer_.viewSet();
  const uint64_t before = views.viewsVersion();
  for (const std::string& path : window_->takeDroppedFiles()) ui_->openModel(path);
  ui_->build(static_cast<float>(deltaSeconds));
  if (ui_->requests().quit) window_->requestClose();

  views.views();  // decodes when the code changed
  const bool changed = views.viewsVersion() != before;
  if (changed) statistics_.decodeMs.push_back(views.lastDecodeMilliseconds());
  const auto uploadStart = Clock::now();
  uploadViews();
  if (changed) statistics_.uploadMs.push_back(millisecondsSince(uploadStart));

  layoutViews();
  if (ui_->requests().frameCamera || needsFraming_) frameCameraOnViews();
  if (ui_->requests().resetCamera) {
    camera_.setYaw(0.0f);
    camera_.setPitch(0.0f);
    frameCameraOnViews();
  }
  if (pendingCameraView_) recallCameraView(*std::exchange(pendingCameraView_, std::nullopt));
  if (ui_->requests().saveCameraView) saveCameraView(*ui_->requests().saveCameraView);
  if (ui_->requests().recallCameraView) recallCameraView(*ui_->requests().recallCameraView);
  // A widget held with the mouse (a slider being dragged) or a camera drag.
  const bool widgetHeld = ImGui::IsAnyItemActive() && ImGui::IsMouseDown(ImGuiMouseButton_Left);
  dragging_ = handleCamera() || widgetHeld || benchDragging_;
  updateHover();
  ui_->drawOverlays(viewRects_);
  ImGui::Render();
  statistics_.interfaceMs.push_back(millisecondsSince(start));

  drawWindow();
  const auto swapStart = Clock::now();
  window_->swapBuffers();
  statistics_.swapMs.push_back(millisecondsSince(swapStart));
  if (screenshotPath) {
    try {
      savePng(*screenshotPath, screenshot());
      ui_->showNotice("Saved the screenshot to " + screenshotPath->string());
    } catch (const std::exception& error) {
      ui_->showError(std::string("Could not save the screenshot:\n") + error.what());
    }
  }
  if (ui_->requests().screenshot) pendingScreenshot_ = ui_->requests().screenshot;
  if (const std::optional<TurntableRequest>& turntable = ui_->requests().turntable) {
    try {
      const std::vector<std::filesystem::path> written = writeTurntable(turntable->folder, turntable->frames);
      ui_->showNotice("Wrote " + std::to_string(written.size()) + " turntable frames to " + turntable->folder.string());
    } catch (const std::exception& error) {
      ui_->showError(std::string("Could not write the turntable:\n") + error.what());
    }
  }
  if (ui_->requests().uiScale) {
    settings_.uiScale = *ui_->requests().uiScale;
    applyUiScale(settings_.uiScale);
  } else if (window_->takeContentScaleChange() && settings_.uiScale == 0.0f) {
    applyUiScale(0.0f);
  }
  statistics_.frameMs.push_back(millisecondsSince(start));
}

void ExplorerApp::applyUiScale(float requested) {
  const float previous = window_->uiScale();
  window_->setUiScale(requested > 0.0f ? requested : window_->contentScale());
  settings_.panelWidth *= window_->uiScale() / previous;
}

void ExplorerApp::saveCameraView(const std::string& name) {
  CameraView view;
  view.name = name;
  view.yaw = camera_.yaw();
  view.pitch = camera_.pitch();
  view.distance = camera_.distance();
  view.fieldOfView = camera_.fieldOfView();
  for (int i = 0; i < 3; ++i) view.target[i] = camera_.target()[i];
  try {
    ui_->showNotice("Saved the camera view '" + settings_.saveCameraView(view).name + "'");
  } catch (const std::invalid_argument& error) {
    ui_->showError(std::string("Could not save the camera view:\n") + error.what());
  }
}

void ExplorerApp::recallCameraView(const std::string& name) {
  const CameraView* view = settings_.cameraView(name);
  if (!view) throw std::runtime_error("no saved camera view named '" + name + "'");
  camera_.setYaw(view->yaw);
  camera_.setPitch(view->pitch);
  camera_.setDistance(view->distance);
  camera_.setFieldOfView(view->fieldOfView);
  camera_.setTarget(glm::vec3(view->target[0], view->target[1], view->target[2]));
}

void ExplorerApp::uploadViews() {
  const std::vector<MeshView>& views = explorer_.viewSet().views();
  if (explorer_.viewSet().viewsVersion() == uploadedVersion_ && meshes_.size() == views.size()) return;
  uploadedVersion_ = explorer_.viewSet().viewsVersion();
  if (!explorer_.hasModel()) {
    meshes_.clear();
    lighterSurface_.clear();
    return;
  }
  const Checkpoint& checkpoint = explorer_.model().checkpoint();
  const Mesh& topology = checkpoint.templateMesh;
  bool lighterSurfaceFound = false;
  const size_t vertexCount = topology.vertexCount();
  // Another number of views is another layout (side by side -> single view): frame it anew.
  if (meshes_.size() != views.size()) needsFraming_ = true;
  while (meshes_.size() < views.size()) meshes_.push_back(std::make_unique<GpuMesh>());
  meshes_.resize(views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    GpuMesh& mesh = *meshes_[i];
    if (mesh.vertexCount() == vertexCount && mesh.triangleCount() == topology.triangles.size()) {
      mesh.updatePositions(views[i].positions.data(), vertexCount);  // in place
    } else {
      mesh.upload(Mesh{views[i].positions, topology.triangles});
      if (!std::exchange(lighterSurfaceFound, true)) {
        const auto budget = static_cast<size_t>(options_.dragTriangles);
        lighterSurface_ = budget > 0 ? lighterSurface(checkpoint.hierarchy, budget) : std::vector<Triangle>();
      }
      mesh.setCoarseTriangles(lighterSurface_);
      needsFraming_ = true;
    }
    if (views[i].colours.empty()) {
      mesh.clearVertexColours();
    } else {
      mesh.setVertexColours(views[i].colours.data(), vertexCount);
    }
  }
}

void ExplorerApp::layoutViews() {
  const glm::ivec2 framebuffer = window_->framebufferSize();
  const glm::ivec2 window = window_->windowSize();
  const float scale = window.x > 0 ? static_cast<float>(framebuffer.x) / static_cast<float>(window.x) : 1.0f;
  const ScreenRect whole = ui_->sceneArea();
  const int sceneLeft = static_cast<int>(std::lround(whole.x * scale));
  sceneViewport_ = Viewport{sceneLeft, 0, std::max(1, framebuffer.x - sceneLeft),
                            std::max(1, framebuffer.y - static_cast<int>(std::lround(whole.y * scale)))};
  const ScreenRect scene = ui_->viewArea();
  const int left = static_cast<int>(std::lround(scene.x * scale));
  const int top = static_cast<int>(std::lround(scene.y * scale));
  const int width = std::max(1, static_cast<int>(std::lround(scene.width * scale)));
  const int height = std::max(1, framebuffer.y - top);
  const int count = std::max<int>(1, static_cast<int>(meshes_.size()));
  viewports_ = tileViewports(width, height, count, count);
  viewRects_.clear();
  for (Viewport& viewport : viewports_) {
    viewport.x += left;  // tiles start at the scene's bottom-left corner, which is the framebuffer's bottom
    viewRects_.push_back(ScreenRect{static_cast<float>(viewport.x) / scale,
                                    static_cast<float>(framebuffer.y - viewport.y - viewport.height) / scale,
                                    static_cast<float>(viewport.width) / scale,
                                    static_cast<float>(viewport.height) / scale});
  }
}

void ExplorerApp::frameCameraOnViews() {
  if (meshes_.empty() || viewports_.empty()) return;
  Scene scene;
  for (const auto& mesh : meshes_) scene.items.push_back(SceneItem{mesh.get(), MeshStyle{}, glm::mat4(1.0f)});
  camera_.frame(scene.bounds(), viewports_.front().aspect());
  needsFraming_ = false;
}

bool ExplorerApp::handleCamera() {
  const ImGuiIO& io = ImGui::GetIO();
  const ScreenRect scene = ui_->sceneArea();
  const bool inside = scene.contains(io.MousePos.x, io.MousePos.y);
  if (io.WantCaptureMouse || !inside) return false;
  const float dx = io.MouseDelta.x, dy = io.MouseDelta.y;
  const bool pan = ImGui::IsMouseDown(1) || (ImGui::IsMouseDown(0) && io.KeyShift);
  if (pan && (dx != 0 || dy != 0)) {
    camera_.pan(-dx / scene.height, dy / scene.height);
  } else if (ImGui::IsMouseDown(0) && (dx != 0 || dy != 0)) {
    camera_.rotate(-dx * 0.01f, dy * 0.01f);
  }
  if (io.MouseWheel != 0) camera_.zoom(std::pow(1.15f, io.MouseWheel));
  if (ImGui::IsMouseDoubleClicked(0)) {
    size_t view = 0;
    if (const auto ray = rayAt(io.MousePos.x, io.MousePos.y, view)) {
      const MeshView& mesh = explorer_.viewSet().views()[view];
      const auto& triangles = explorer_.model().checkpoint().templateMesh.triangles;
      const std::array<float, 3> origin{(*ray)[0], (*ray)[1], (*ray)[2]}, direction{(*ray)[3], (*ray)[4], (*ray)[5]};
      if (const auto hit = pickVertex(mesh.positions.data(), mesh.positions.size() / 3, triangles, origin, direction)) {
        camera_.setTarget(glm::vec3(origin[0], origin[1], origin[2]) +
                          hit->distance * glm::vec3(direction[0], direction[1], direction[2]));
      }
    }
  }
  return ImGui::IsMouseDown(0) || ImGui::IsMouseDown(1);
}

std::optional<std::array<float, 6>> ExplorerApp::rayAt(float x, float y, size_t& view) const {
  for (size_t i = 0; i < viewRects_.size(); ++i) {
    const ScreenRect& rect = viewRects_[i];
    if (!rect.contains(x, y)) continue;
    view = i;
    const float ndcX = 2.0f * (x - rect.x) / rect.width - 1.0f;
    const float ndcY = 1.0f - 2.0f * (y - rect.y) / rect.height;
    const glm::mat4 inverse = glm::inverse(camera_.projectionMatrix(viewports_[i].aspect()) * camera_.viewMatrix());
    glm::vec4 nearPoint = inverse * glm::vec4(ndcX, ndcY, -1.0f, 1.0f);
    glm::vec4 farPoint = inverse * glm::vec4(ndcX, ndcY, 1.0f, 1.0f);
    const glm::vec3 from = glm::vec3(nearPoint) / nearPoint.w;
    const glm::vec3 direction = glm::normalize(glm::vec3(farPoint) / farPoint.w - from);
    return std::array<float, 6>{from.x, from.y, from.z, direction.x, direction.y, direction.z};
  }
  return std::nullopt;
}

void ExplorerApp::updateHover() {
  auto& hover = explorer_.viewSet().hover();
  hover.reset();
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureMouse || !explorer_.hasModel()) return;
  size_t view = 0;
  const auto ray = rayAt(io.MousePos.x, io.MousePos.y, view);
  const std::vector<MeshView>& views = explorer_.viewSet().views();
  if (!ray || view >= views.size()) return;
  const MeshView& mesh = views[view];
  const std::array<float, 3> origin{(*ray)[0], (*ray)[1], (*ray)[2]}, direction{(*ray)[3], (*ray)[4], (*ray)[5]};
  const auto hit = pickVertex(mesh.positions.data(), mesh.positions.size() / 3,
                              explorer_.model().checkpoint().templateMesh.triangles, origin, direction);
  if (!hit) return;
  HoverInfo info;
  info.view = view;
  info.vertex = hit->vertex;
  info.error = mesh.errors.empty() ? -1.0f : mesh.errors[static_cast<size_t>(hit->vertex)];
  hover = info;
}

void ExplorerApp::drawWindow() {
  const glm::ivec2 size = window_->framebufferSize();
  const auto drawStart = Clock::now();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, size.x, size.y);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const bool lighter = dragging_ && ui_->display().lighterWhileDragging && !lighterSurface_.empty();
  if (lighter) ++statistics_.lighterFrames;
  statistics_.trianglesDrawn = drawViews(lighter);
  window_->renderImGui();
  statistics_.drawMs.push_back(millisecondsSince(drawStart));
}

size_t ExplorerApp::drawViews(bool lighter) {
  size_t triangles = 0;
  MeshStyle style;
  style.coarse = lighter;
  style.flatShading = ui_->display().flatShading;
  style.wireframe = ui_->display().wireframe;
  for (size_t i = 0; i < meshes_.size() && i < viewports_.size(); ++i) {
    MeshStyle itemStyle = style;
    itemStyle.useVertexColours = meshes_[i]->hasVertexColours();
    Scene scene;
    scene.items.push_back(SceneItem{meshes_[i].get(), itemStyle, glm::mat4(1.0f)});
    renderer_->drawScene(scene, camera_, viewports_[i]);
    triangles += meshes_[i]->drawnTriangleCount(itemStyle.coarse);
  }
  // Behind the meshes and only in the scene (the views and the colour bar's strip): the panel covers the rest.
  renderer_->drawBackgroundBehindScene(Background{}, sceneViewport_);
  return triangles;
}

Image ExplorerApp::screenshot() {
  const glm::ivec2 size = window_->framebufferSize();
  OffscreenTarget target(size.x, size.y);
  return target.render([&] {
    drawViews();
    window_->renderImGui();
  });
}

Image ExplorerApp::sceneImage() {
  const glm::ivec2 size = window_->framebufferSize();
  OffscreenTarget target(size.x, size.y);
  const Image whole = target.render([&] { drawViews(); });
  // The viewport counts rows from the bottom (GL); the image from the top.
  const int x0 = std::clamp(sceneViewport_.x, 0, whole.width);
  const int width = std::clamp(sceneViewport_.width, 0, whole.width - x0);
  const int top = std::clamp(whole.height - sceneViewport_.y - sceneViewport_.height, 0, whole.height);
  const int height = std::clamp(sceneViewport_.height, 0, whole.height - top);
  Image scene;
  scene.width = width;
  scene.height = height;
  scene.pixels.reserve(static_cast<size_t>(width) * static_cast<size_t>(height) * 4);
  for (int y = top; y < top + height; ++y) {
    const uint8_t* row = whole.pixel(x0, y);
    scene.pixels.insert(scene.pixels.end(), row, row + 4 * static_cast<size_t>(width));
  }
  return scene;
}

std::vector<std::filesystem::path> ExplorerApp::writeTurntable(const std::filesystem::path& folder, int frames) {
  if (frames < 2) throw std::runtime_error("a turntable needs at least 2 frames, got " + std::to_string(frames));
  std::error_code error;
  std::filesystem::create_directories(folder, error);
  if (error) throw std::runtime_error(folder.string() + ": cannot create the folder: " + error.message());
  const OrbitCamera start = camera_;
  std::vector<std::filesystem::path> written;
  try {
    for (int k = 0; k < frames; ++k) {
      camera_.setYaw(start.yaw() + 2.0f * glm::pi<float>() * static_cast<float>(k) / static_cast<float>(frames));
      char name[32];
      std::snprintf(name, sizeof name, "turntable-%03d.png", k);
      written.push_back(folder / name);
      savePng(written.back(), sceneImage());
    }
  } catch (...) {
    camera_ = start;
    throw;
  }
  camera_ = start;
  return written;
}

std::filesystem::path ExplorerApp::startBenchTraining() {
  TrainingSession& session = ui_->training();
  TrainingForm& form = session.form();
  form.generateDefaultDataset = options_.benchTraining == "default";
  if (!form.generateDefaultDataset) form.datasetFolder = options_.benchTraining;
  form.untilConvergence = false;
  form.epochs = 1000;  // longer than any benchmark: it is stopped afterwards
  form.saveEveryEpochs = 0;
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("n3dmm-bench-training-" + std::to_string(::getpid()));
  form.output = (folder / "bench.n3dmm").string();
  session.start(explorer_);
  // Dragging: the viewer keeps the opened model, so that the slider benchmark with and without training
  // decodes the same network. Idle: it follows the run, as a user watching it would.
  session.setFollowing(options_.benchFrames == 0, explorer_);
  // Frames go on while the run prepares, as a user would see them, but only training frames count.
  while (session.state() != TrainerState::Running) {
    if (isFinal(session.state())) throw std::runtime_error("the background run ended: " + session.message());
    frame(1.0 / 60.0);
  }
  statistics_ = FrameStatistics{};
  return folder;
}

void ExplorerApp::finishBenchTraining(const std::filesystem::path& folder) {
  TrainingSession& session = ui_->training();
  if (const auto& latest = session.latestEvent()) {
    std::printf("background training (%s, %d threads, lowered priority): %.1f meshes/s, epoch %d, step %lld of %lld\n",
                options_.benchTraining.c_str(), session.trainerThreads(), latest->progress.meshesPerSecond,
                latest->progress.epoch + 1, static_cast<long long>(latest->progress.stepInEpoch),
                static_cast<long long>(latest->progress.stepsPerEpoch));
  }
  const auto stopped = Clock::now();
  session.stop();
  while (session.state() == TrainerState::Running || session.state() == TrainerState::Paused) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    session.update(explorer_, settings_);
  }
  std::printf("stop: left training after %.0f ms; ", millisecondsSince(stopped));
  session.wait();
  session.update(explorer_, settings_);
  std::printf("%s after %.1f s in all\n", trainerStateName(session.state()), millisecondsSince(stopped) / 1000);
  std::error_code ignored;
  std::filesystem::remove_all(folder, ignored);
}

int ExplorerApp::frameLoop(double seconds) {
  // After input, frames go on for a moment so that ImGui's hover states and popups settle.
  constexpr double kSettleSeconds = 0.25;
  const auto start = Clock::now();
  auto last = start, lastInput = start;
  int frames = 0;
  for (;;) {
    if (seconds > 0 && millisecondsSince(start) >= 1000 * seconds) return frames;
    if (window_->shouldClose()) {
      if (ui_->mayClose()) return frames;
      window_->cancelClose();  // the question about the training run shows in the next frame
      lastInput = Clock::now();
    }
    const auto now = Clock::now();
    frame(std::chrono::duration<double>(now - last).count());
    ++frames;
    last = now;
    const double pause = pendingScreenshot_ ? 0 : ui_->idlePause();
    if (pause > 0 && millisecondsSince(lastInput) > 1000 * kSettleSeconds && window_->waitEvents(pause)) {
      lastInput = Clock::now();
    }
  }
}

int ExplorerApp::run() {
  if (!options_.scripted()) {
    frameLoop(0);
    return 0;
  }
  const std::filesystem::path trainingFolder = options_.benchTraining.empty() ? std::filesystem::path()
                                                                              : startBenchTraining();
  if (options_.benchIdleSeconds > 0) {
    const int frames = frameLoop(options_.benchIdleSeconds);
    std::printf("idle window for %.0f s: %d frames drawn (%.1f per second)\n", options_.benchIdleSeconds, frames,
                frames / options_.benchIdleSeconds);
    if (!options_.screenshot.empty()) {
      savePng(options_.screenshot, screenshot());
      std::cout << "wrote " << options_.screenshot << "\n";
    }
    if (!trainingFolder.empty()) finishBenchTraining(trainingFolder);
    return 0;
  }
  const int frames = options_.benchFrames > 0 ? options_.benchFrames : options_.frames > 0 ? options_.frames : 3;
  benchDragging_ = options_.benchFrames > 0;
  for (int i = 0; i < frames; ++i) {
    if (options_.benchFrames > 0 && explorer_.hasModel()) {
      // A slider sweep: every frame moves one dimension, as a user dragging would (and is drawn as a drag is).
      const int dimension = (i / 30) % explorer_.latent().size();
      explorer_.latent().setSliderValue(dimension, 2.5f * std::sin(0.2f * static_cast<float>(i)));
    }
    frame(1.0 / 60.0);
  }
  if (!ui_->pendingError().empty()) throw std::runtime_error(ui_->pendingError());
  if (!options_.screenshot.empty()) {
    savePng(options_.screenshot, screenshot());
    std::cout << "wrote " << options_.screenshot << "\n";
  }
  if (!options_.turntable.empty()) {
    const std::vector<std::filesystem::path> written = writeTurntable(options_.turntable, options_.turntableFrames);
    std::cout << "wrote " << written.size() << " turntable frames to " << options_.turntable << "\n";
  }
  if (options_.benchFrames > 0) {
    // The first frames build fonts and shaders; leave them out.
    const size_t warmup = std::min<size_t>(10, statistics_.frameMs.size() / 4);
    const std::vector<double> measured(statistics_.frameMs.begin() + static_cast<long>(warmup),
                                       statistics_.frameMs.end());
    const std::vector<double> interface(statistics_.interfaceMs.begin() + static_cast<long>(warmup),
                                        statistics_.interfaceMs.end());
    const Summary frame = summarise(measured), decode = summarise(statistics_.decodeMs),
                  upload = summarise(statistics_.uploadMs), cpu = summarise(interface),
                  swap = summarise(statistics_.swapMs), draw = summarise(statistics_.drawMs);
    const glm::ivec2 size = window_->framebufferSize();
    std::printf("frames %zu at %d x %d: mean %.2f ms, p95 %.2f ms, max %.2f ms\n", measured.size(), size.x, size.y,
                frame.mean, frame.p95, frame.max);
    std::printf("decode per change: mean %.2f ms, p95 %.2f ms; normals + upload: mean %.2f ms, p95 %.2f ms\n",
                decode.mean, decode.p95, upload.mean, upload.p95);
    std::printf("before drawing (events, panels, decode, upload): mean %.2f ms, p95 %.2f ms; drawing calls: mean "
                "%.2f ms, p95 %.2f ms; swap (waits for the drawing): mean %.2f ms, p95 %.2f ms\n",
                cpu.mean, cpu.p95, draw.mean, draw.p95, swap.mean, swap.p95);
    const size_t triangles = meshes_.empty() ? 0 : meshes_.front()->triangleCount();
    if (statistics_.lighterFrames > 0) {
      std::printf("dragging: %d frames drawn with the lighter surface (%zu of %zu triangles; --drag-triangles)\n",
                  statistics_.lighterFrames, meshes_.front()->coarseTriangleCount(), triangles);
    } else {
      std::printf("dragging: every frame drawn in full (%zu triangles)\n", triangles);
    }
  }
  if (!trainingFolder.empty()) finishBenchTraining(trainingFolder);
  return 0;
}

}  // namespace n3dmm
