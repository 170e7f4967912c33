#pragma once
// The mesh exporter: the Export section's choices, and the files they make (format by extension: .obj,
// .ply, .glb, .gltf; atomic; std::runtime_error naming the file on failure). The current mesh is the
// decoded code, or with the heatmap the chosen reconstruction's view with its colours (the shown map and
// range) and raw errors. The walk bakes the current interpolation (A to B, or the extrapolation range) into
// a glTF morph-target animation. Both scale the coordinates as exportScaleFor says. Its panel is the
// Export section (mesh_exporter_panel.cpp).
#include <filesystem>
#include <optional>
#include <string>

#include "ui/browse_purpose.h"
#include "ui/latent_editor.h"
#include "ui/latent_operations.h"
#include "ui/loaded_model.h"
#include "ui/sample_library.h"
#include "ui/view_set.h"

namespace n3dmm {

class ItemLocator;

// How the current mesh is written.
struct MeshExportChoice {
  // With the heatmap's colours and raw errors: those of the view made by heatmapOf (side by side shows
  // both reconstructions; the heatmap view shows one).
  bool withHeatmap = false;
  Reconstructor heatmapOf = Reconstructor::Network;
  std::optional<double> scale;  // none: the format's convention (glTF in metres; exportScaleFor)
  float turntableSeconds = 0;    // > 0, glTF only: the mesh turns once about the vertical axis this often
};

class MeshExporter {
 public:
  MeshExporter(const LoadedModel& loaded, const LatentEditor& latent, SampleLibrary& samples,
               const LatentOperations& operations, ViewSet& views)
      : loaded_(loaded), latent_(latent), samples_(samples), operations_(operations), views_(views) {}

  void exportCurrentMesh(const std::filesystem::path& path, const MeshExportChoice& choice);
  // `steps` frames, secondsPerFrame apart; scale: none for the format's convention.
  void exportInterpolationWalk(const std::filesystem::path& path, int steps, float secondsPerFrame = 0.1f,
                               std::optional<double> scale = std::nullopt);
  // The same with the Export section's choices, for the file the dialog returned.
  void exportChosenMesh(const std::filesystem::path& path);
  void exportChosenWalk(const std::filesystem::path& path);

  // The Export section: the heatmap, scale and turntable choices, and the buttons that ask for the dialogs.
  void buildUI(ItemLocator& items, std::optional<BrowsePurpose>& browse);

 private:
  std::optional<double> chosenScale() const;

  const LoadedModel& loaded_;
  const LatentEditor& latent_;
  SampleLibrary& samples_;
  const LatentOperations& operations_;
  ViewSet& views_;
  // The Export section's choices.
  bool withHeatmap_ = false;
  Reconstructor heatmapOf_ = Reconstructor::Network;
  bool scaleAutomatic_ = true;  // glTF in metres, OBJ and PLY in the model's units
  float scale_ = 1.0f;
  bool turntable_ = false;  // glTF: the mesh on a turntable animation
  float turntableSeconds_ = 8.0f;
  int walkSteps_ = 30;
};

}  // namespace n3dmm
