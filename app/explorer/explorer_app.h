#pragma once
// The explorer window's frame loop over the libraries: poll events -> ImGui frame -> panels -> decode if
// the code changed -> upload -> draw the views -> draw ImGui -> swap. Also the scripted runs (frames,
// screenshot, benchmark) and the injected input that tests drive the real UI with.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/explorer/explorer_options.h"
#include "renderer/app_window.h"
#include "renderer/gpu_mesh.h"
#include "renderer/image.h"
#include "renderer/orbit_camera.h"
#include "renderer/scene_renderer.h"
#include "renderer/viewport.h"
#include "ui/explorer.h"
#include "ui/explorer_settings.h"
#include "ui/explorer_ui.h"

namespace n3dmm {

// Mouse state that replaces the real pointer for a frame (tests, automation).
struct InjectedInput {
  float x = 0, y = 0;  // ImGui coordinates
  bool left = false, right = false;
  float wheel = 0;
  int key = 0;  // a key held down (GLFW key code, e.g. 'Q'), 0 for none
  bool ctrl = false;
};

struct FrameStatistics {
  std::vector<double> frameMs;   // whole frames, event poll to swap
  std::vector<double> decodeMs;  // network decodes (frames whose code changed)
  std::vector<double> uploadMs;  // normals + colours + buffer updates of those frames
  std::vector<double> drawMs;       // issuing the views' and the interface's drawing (llvmpipe: vertex work)
  std::vector<double> swapMs;       // the buffer swap, which waits for the GPU (or llvmpipe) to finish
  std::vector<double> interfaceMs;  // the part of each frame before drawing: events, panels, decode, upload
  int lighterFrames = 0;            // frames whose meshes were drawn as their lighter surface (dragging)
  size_t trianglesDrawn = 0;        // by the last frame's views
};

// The bundled model: next to an installed binary (../share/n3dmm/), else the source tree's resources/.
std::filesystem::path defaultModelPath();

class ExplorerApp {
 public:
  // Opens the window (hidden for scripted runs) and the model, dataset, sample and code the options name.
  // Scripted runs throw std::runtime_error on any of those errors; interactive runs show them in the
  // error modal instead.
  explicit ExplorerApp(const ExplorerOptions& options);
  ~ExplorerApp();

  // Interactive: frames until the window closes. Scripted: the requested frames, screenshot and report.
  int run();
  void frame(double deltaSeconds);
  // The last frame (3D views and interface) rendered offscreen at the framebuffer's size.
  Image screenshot();
  // The 3D views alone (no interface), the scene area of the framebuffer.
  Image sceneImage();
  // Writes frames PNGs folder/turntable-000.png, ... of the scene with the camera turned about the vertical
  // axis through its target by 360 / frames degrees each, from where it is; the camera is left as it was.
  // Creates the folder. Throws std::runtime_error naming the file that could not be written.
  std::vector<std::filesystem::path> writeTurntable(const std::filesystem::path& folder, int frames);

  Explorer& explorer() { return explorer_; }
  ExplorerUi& ui() { return *ui_; }
  OrbitCamera& camera() { return camera_; }
  const FrameStatistics& statistics() const { return statistics_; }
  void setInjectedInput(const std::optional<InjectedInput>& input) { injected_ = input; }
  // The views' viewports in framebuffer pixels (GL origin), as the last frame laid them out.
  const std::vector<Viewport>& viewports() const { return viewports_; }
  glm::ivec2 framebufferSize() const { return window_->framebufferSize(); }
  glm::ivec2 windowSize() const { return window_->windowSize(); }

 private:
  // --bench-training: starts the run, frames until it trains, returns its scratch folder.
  std::filesystem::path startBenchTraining();
  // Prints the run's throughput, stops it (timing the stop), removes its folder.
  void finishBenchTraining(const std::filesystem::path& folder);
  // The interactive loop: frames when something changes (input, playback, a training run's progress),
  // sleeping in between so the cores stay free for a background run. Until the window may close, or for
  // `seconds` when > 0. Returns the frames drawn.
  int frameLoop(double seconds);
  void applyInjectedInput();
  void uploadViews();
  void layoutViews();
  // Orbits, pans and zooms by the mouse over the scene; true while a button is held there (a camera drag).
  bool handleCamera();
  void updateHover();
  // Clears the window and draws the views (lighter while dragging) and the interface, timed.
  void drawWindow();
  // lighter: meshes that have a lighter surface are drawn as it (the frame loop while dragging). Returns the
  // triangles drawn.
  size_t drawViews(bool lighter = false);
  void frameCameraOnViews();
  std::optional<std::array<float, 6>> rayAt(float x, float y, size_t& view) const;
  // Between frames: the interface at the scale asked for (0: the monitor's), the side panel widened to match.
  void applyUiScale(float requested);
  void saveCameraView(const std::string& name);
  void recallCameraView(const std::string& name);  // throws std::runtime_error for an unknown name

  ExplorerOptions options_;
  ExplorerSettings settings_;
  std::filesystem::path settingsFile_;
  std::string imguiIniPath_;
  std::unique_ptr<AppWindow> window_;
  std::unique_ptr<SceneRenderer> renderer_;
  Explorer explorer_;
  std::unique_ptr<ExplorerUi> ui_;
  OrbitCamera camera_;
  std::vector<std::unique_ptr<GpuMesh>> meshes_;
  uint64_t uploadedVersion_ = 0;
  std::vector<Viewport> viewports_;
  Viewport sceneViewport_;  // all of the scene area: the views and the colour bar's strip
  std::vector<ScreenRect> viewRects_;
  std::optional<InjectedInput> injected_;
  int injectedKeyDown_ = 0;  // the key the last injected frame held, released when the next one does not
  bool previousLeft_ = false, previousRight_ = false;
  bool needsFraming_ = true;
  // Whether this frame drags a slider, a value or the camera (or the benchmark's sweep does).
  bool dragging_ = false, benchDragging_ = false;
  // The uploaded template's lighter surface for dragging: none for small meshes or with --drag-triangles 0.
  std::vector<Triangle> lighterSurface_;
  // A screenshot the UI asked for, taken in the next frame: the one that asked still draws its dialog.
  std::optional<std::filesystem::path> pendingScreenshot_;
  std::optional<std::string> pendingCameraView_;  // applied once the first frame has framed the mesh
  FrameStatistics statistics_;
};

}  // namespace n3dmm
