#pragma once
// The explorer's command line: an optional model file, and the scripted interface used by tests, figures
// and benchmarks (render N frames, write a screenshot, print frame-time statistics, exit).
#include <optional>
#include <string>

namespace n3dmm {

struct ExplorerOptions {
  std::string model;  // empty: the bundled default model
  std::string dataset;
  std::string view;    // shaded, heatmap, side-by-side
  std::string sample;  // test:12, train:3, bundled:0
  std::string code;    // "z1, z2, ..."
  std::string colourMap;
  std::string cameraView;  // a saved camera view's name
  float uiScale = 0;       // > 0: text and widget scale for this run (the saved setting stays)
  std::string screenshot;
  std::string turntable;    // a folder: write PNG frames of the camera going round, then exit
  int turntableFrames = 36;
  int frames = 0;       // > 0: scripted, exit after that many frames
  int benchFrames = 0;  // > 0: scripted benchmark, a latent change every frame
  double benchIdleSeconds = 0;  // > 0: scripted, the interactive loop without input for that long
  std::string benchTraining;    // with a benchmark: "default" or a dataset folder to train on meanwhile
  int width = 0, height = 0;  // 0: the remembered window size
  int msaa = -1;              // multisampling; -1: 4, or none on a software rasteriser
  // While dragging, meshes of more triangles are drawn as their finest hierarchy level within it; 0: never.
  // Under llvmpipe at 1280 x 800 a 50,000-triangle level still cost a 101,841-vertex model's frame 33-34 ms
  // (p95), its 12,700-triangle level 25-27 ms.
  int dragTriangles = 20000;
  bool help = false;
  bool version = false;

  bool scripted() const {
    return frames > 0 || benchFrames > 0 || benchIdleSeconds > 0 || !screenshot.empty() || !turntable.empty();
  }
};

// Throws std::runtime_error naming the bad argument.
ExplorerOptions parseExplorerOptions(int argc, const char* const* argv);
const char* explorerUsage();

}  // namespace n3dmm
