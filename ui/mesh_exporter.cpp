#include "ui/mesh_exporter.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "model/io/export_mesh.h"
#include "model/io/gltf_export.h"
#include "model/io/latent_walk.h"

namespace n3dmm {
namespace {

ExportInfo exportInfoOf(const LoadedModel& loaded, const std::string& name) {
  ExportInfo info;
  info.name = name;
  info.properties.emplace_back("model_file", loaded.name);
  info.modelMetadata = loaded.model->checkpoint().metadata;
  return info;
}

}  // namespace

void MeshExporter::exportCurrentMesh(const std::filesystem::path& path, const MeshExportChoice& choice) {
  if (!loaded_.model) throw std::runtime_error("no model is open");
  const std::vector<Triangle>& triangles = loaded_.model->checkpoint().templateMesh.triangles;
  const ExportScale scale = exportScaleFor(exportFormatForPath(path), loaded_.units(), choice.scale);
  ExportInfo info = exportInfoOf(loaded_, "n3dmm " + std::string(choice.withHeatmap ? "heatmap" : "decoded code"));
  info.properties.emplace_back("code", latent_.codeText());
  if (samples_.selected()) info.properties.emplace_back("selected_mesh", samples_.label(*samples_.selected()));
  info.properties.emplace_back("scale", scale.description);
  ExportMesh mesh;
  if (!choice.withHeatmap) {
    mesh = makeExportMesh(loaded_.model->decode(latent_.code().data(), 1), triangles);
  } else {
    const std::vector<MeshView>& shown = views_.views();
    const auto view = std::find_if(shown.begin(), shown.end(), [&](const MeshView& v) {
      return !v.errors.empty() && v.reconstructor == choice.heatmapOf;
    });
    if (view == shown.end()) {
      throw std::runtime_error(std::string("no view shows the errors of ") +
                               (choice.heatmapOf == Reconstructor::Network ? "the network" : "PCA") +
                               ": choose the side-by-side view, or the heatmap view of it, and a mesh first");
    }
    const auto [low, high] = views_.heatmapRange();
    const ColourMap colourMap = views_.heatmap().colourMap;
    info.properties.emplace_back("view", view->title);
    info.properties.emplace_back("colour_map", colourMapName(colourMap));
    info.properties.emplace_back("error_range", std::to_string(low) + " .. " + std::to_string(high) + " " +
                                                    loaded_.units());
    mesh = makeHeatmapExportMesh(view->positions, triangles, view->errors, low, high, colourMap);
  }
  scaleCoordinates(mesh.positions, scale.factor);
  if (choice.turntableSeconds > 0) {
    const ExportFormat format = exportFormatForPath(path);
    if (format != ExportFormat::Glb && format != ExportFormat::Gltf) {
      throw std::runtime_error(path.string() + ": a turntable animation needs glTF (.glb or .gltf)");
    }
    info.properties.emplace_back("turntable_seconds", std::to_string(choice.turntableSeconds));
    writeTurntableGltf(path, mesh, choice.turntableSeconds, info);
    return;
  }
  exportMesh(path, mesh, info);
}

void MeshExporter::exportInterpolationWalk(const std::filesystem::path& path, int steps, float secondsPerFrame,
                                           std::optional<double> scale) {
  if (!loaded_.model) throw std::runtime_error("no model is open");
  if (const std::string missing = operations_.interpolationMissing(); !missing.empty()) {
    throw std::runtime_error("the walk needs both ends of the interpolation: " + missing);
  }
  const InterpolationState& interpolation = operations_.interpolation();
  const std::vector<float> from = samples_.code(*interpolation.from), to = samples_.code(*interpolation.to);
  // With extrapolation on, the walk covers the alpha slider's whole range.
  const float low = interpolation.extrapolate ? -interpolation.extrapolationLimit : 0.0f;
  const float high = interpolation.extrapolate ? interpolation.extrapolationLimit : 1.0f;
  const std::vector<std::vector<float>> codes =
      interpolationWalkCodes(interpolateCodes(from, to, low), interpolateCodes(from, to, high), steps);
  std::vector<std::string> names;
  for (int k = 0; k < steps; ++k) {
    char name[48];
    std::snprintf(name, sizeof name, "alpha %.3f",
                  low + (high - low) * static_cast<float>(k) / static_cast<float>(steps - 1));
    names.emplace_back(name);
  }
  MorphWalk walk = decodeWalk(*loaded_.model, codes, names);
  walk.secondsPerFrame = secondsPerFrame;
  const ExportScale fileScale = exportScaleFor(exportFormatForPath(path), loaded_.units(), scale);
  for (std::vector<float>& frame : walk.frames) scaleCoordinates(frame, fileScale.factor);
  ExportInfo info = exportInfoOf(loaded_, "n3dmm interpolation walk");
  info.properties.emplace_back("from", samples_.label(*interpolation.from));
  info.properties.emplace_back("to", samples_.label(*interpolation.to));
  info.properties.emplace_back("scale", fileScale.description);
  writeMorphWalkGltf(path, walk, info);
}

std::optional<double> MeshExporter::chosenScale() const {
  return scaleAutomatic_ ? std::nullopt : std::optional<double>(scale_);
}

void MeshExporter::exportChosenMesh(const std::filesystem::path& path) {
  exportCurrentMesh(path, {withHeatmap_, heatmapOf_, chosenScale(), turntable_ ? turntableSeconds_ : 0.0f});
}

void MeshExporter::exportChosenWalk(const std::filesystem::path& path) {
  exportInterpolationWalk(path, walkSteps_, 0.1f, chosenScale());
}

}  // namespace n3dmm
