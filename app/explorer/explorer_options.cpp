#include "app/explorer/explorer_options.h"

#include <cerrno>
#include <cstdlib>
#include <stdexcept>

namespace n3dmm {
namespace {

int parseCount(const std::string& option, const std::string& text, int low, int high) {
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || value < low || value > high) {
    throw std::runtime_error(option + ": expected an integer in [" + std::to_string(low) + ", " +
                             std::to_string(high) + "], got '" + text + "'");
  }
  return static_cast<int>(value);
}

}  // namespace

const char* explorerUsage() {
  return "n3dmm-explorer: explore a Neural 3D Morphable Model in real time\n"
         "\n"
         "Usage: n3dmm-explorer [MODEL.n3dmm] [options]\n"
         "Without MODEL the bundled default face model opens.\n"
         "\n"
         "Options:\n"
         "  --dataset DIR        open a dataset of the model's topology (browse meshes, fit attribute sliders)\n"
         "  --view MODE          shaded, heatmap or side-by-side (ground truth | PCA | network)\n"
         "  --sample S           show a mesh and load its code: test:12, train:3 (with --dataset) or bundled:0\n"
         "  --z \"z1,z2,...\"      start from this latent code\n"
         "  --colour-map NAME    viridis, turbo, magma, inferno or coolwarm\n"
         "  --camera-view NAME   start from a camera view saved in the View section\n"
         "  --ui-scale S         text and widget scale, 0.5 to 4 (default: the monitor's, or View > Interface scale)\n"
         "  --width W --height H window size in screen coordinates\n"
         "  --msaa N             multisampling (0 to 16; default 4, none on a software rasteriser)\n"
         "  --drag-triangles N   while a slider or the camera is dragged, draw meshes of more than N triangles\n"
         "                       as their finest hierarchy level of at most N (default 20000; 0: never)\n"
         "Scripted runs (no interaction; they leave the saved settings alone):\n"
         "  --frames N           render N frames and exit 0\n"
         "  --screenshot FILE    write the last frame to a PNG (3 frames unless --frames says otherwise)\n"
         "  --turntable DIR      write PNG frames of the 3D view with the camera going once round the mesh\n"
         "  --turntable-frames N frames in the turntable (default 36)\n"
         "  --bench-frames N     change the code every frame for N frames, as a drag of a slider would; print\n"
         "                       frame and decode times\n"
         "  --bench-idle S       run the window's own frame loop for S seconds without input (it redraws only\n"
         "                       when something changes); print the frames drawn\n"
         "  --bench-training D   during either benchmark, train an autoencoder in the background on D (a\n"
         "                       dataset folder, or 'default' for the default synthetic heads); print its meshes/s\n"
         "  --version, --help\n";
}

ExplorerOptions parseExplorerOptions(int argc, const char* const* argv) {
  ExplorerOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(word + " needs a value (see --help)");
      return argv[++i];
    };
    if (word == "--help" || word == "-h") {
      options.help = true;
    } else if (word == "--version") {
      options.version = true;
    } else if (word == "--dataset") {
      options.dataset = value();
    } else if (word == "--view") {
      options.view = value();
      if (options.view != "shaded" && options.view != "heatmap" && options.view != "side-by-side") {
        throw std::runtime_error("--view: expected shaded, heatmap or side-by-side, got '" + options.view + "'");
      }
    } else if (word == "--sample") {
      options.sample = value();
    } else if (word == "--z") {
      options.code = value();
    } else if (word == "--colour-map" || word == "--color-map") {
      options.colourMap = value();
    } else if (word == "--camera-view") {
      options.cameraView = value();
    } else if (word == "--ui-scale") {
      const std::string text = value();
      char* end = nullptr;
      options.uiScale = std::strtof(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !(options.uiScale >= 0.5f && options.uiScale <= 4.0f)) {
        throw std::runtime_error("--ui-scale: expected a number from 0.5 to 4, got '" + text + "'");
      }
    } else if (word == "--screenshot") {
      options.screenshot = value();
    } else if (word == "--turntable") {
      options.turntable = value();
    } else if (word == "--turntable-frames") {
      options.turntableFrames = parseCount(word, value(), 2, 3600);
    } else if (word == "--frames") {
      options.frames = parseCount(word, value(), 1, 1000000);
    } else if (word == "--bench-frames") {
      options.benchFrames = parseCount(word, value(), 1, 1000000);
    } else if (word == "--bench-idle") {
      options.benchIdleSeconds = parseCount(word, value(), 1, 86400);
    } else if (word == "--bench-training") {
      options.benchTraining = value();
    } else if (word == "--drag-triangles") {
      options.dragTriangles = parseCount(word, value(), 0, 100000000);
    } else if (word == "--msaa") {
      options.msaa = parseCount(word, value(), 0, 16);
    } else if (word == "--width") {
      options.width = parseCount(word, value(), 320, 8192);
    } else if (word == "--height") {
      options.height = parseCount(word, value(), 240, 8192);
    } else if (!word.empty() && word[0] == '-') {
      throw std::runtime_error("unknown option '" + word + "' (see --help)");
    } else if (options.model.empty()) {
      options.model = word;
    } else {
      throw std::runtime_error("one model file at a time: '" + options.model + "' and '" + word + "'");
    }
  }
  if (!options.benchTraining.empty() && options.benchFrames == 0 && options.benchIdleSeconds == 0) {
    throw std::runtime_error("--bench-training needs --bench-frames or --bench-idle");
  }
  if (options.benchFrames > 0 && options.benchIdleSeconds > 0) {
    throw std::runtime_error("--bench-frames and --bench-idle: one benchmark at a time");
  }
  return options;
}

}  // namespace n3dmm
