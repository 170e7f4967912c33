#include "model/io/export_mesh.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "model/geometry/vertex_normals.h"
#include "model/io/export_text.h"
#include "model/io/gltf_export.h"
#include "model/io/obj_export.h"
#include "model/io/ply_export.h"

namespace n3dmm {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& field, const std::string& what) {
  throw std::runtime_error(path.string() + ": " + field + ": " + what);
}

std::string numberText(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", value);
  return buffer;
}

// Normals are unit length to within what float rounding of a normalised vector gives; glTF validators
// allow 4e-4 (the Khronos validator's tolerance), which is also a sane bound for OBJ and PLY consumers.
constexpr float kUnitTolerance = 4e-4f;

}  // namespace

ExportFormat exportFormatForPath(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".obj") return ExportFormat::Obj;
  if (extension == ".ply") return ExportFormat::Ply;
  if (extension == ".glb") return ExportFormat::Glb;
  if (extension == ".gltf") return ExportFormat::Gltf;
  fail(path, "format",
       "unsupported export extension '" + extension + "' (supported: .obj, .ply, .glb, .gltf)");
}

const char* exportFormatExtension(ExportFormat format) {
  switch (format) {
    case ExportFormat::Obj: return ".obj";
    case ExportFormat::Ply: return ".ply";
    case ExportFormat::Glb: return ".glb";
    case ExportFormat::Gltf: return ".gltf";
  }
  return "";
}

void validateExportMesh(const ExportMesh& mesh, const std::filesystem::path& path) {
  if (mesh.positions.empty() || mesh.positions.size() % 3 != 0) {
    fail(path, "positions",
         "expected a non-zero multiple of 3 floats, found " + std::to_string(mesh.positions.size()));
  }
  const size_t vertexCount = mesh.vertexCount();
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!std::isfinite(mesh.positions[i])) {
      fail(path, "positions",
           "expected finite coordinates, found " + numberText(mesh.positions[i]) + " at vertex " +
               std::to_string(i / 3));
    }
  }
  if (mesh.triangles.empty()) fail(path, "triangles", "expected at least one triangle, found none");
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int32_t index : mesh.triangles[t]) {
      if (index < 0 || static_cast<size_t>(index) >= vertexCount) {
        fail(path, "triangle " + std::to_string(t),
             "expected vertex indices in [0, " + std::to_string(vertexCount) + "), found " +
                 std::to_string(index));
      }
    }
  }
  if (!mesh.normals.empty()) {
    if (mesh.normals.size() != mesh.positions.size()) {
      fail(path, "normals",
           "expected " + std::to_string(mesh.positions.size()) + " floats (one unit vector per vertex), found " +
               std::to_string(mesh.normals.size()));
    }
    for (size_t v = 0; v < vertexCount; ++v) {
      const float* n = &mesh.normals[3 * v];
      const float length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!(std::fabs(length - 1.0f) <= kUnitTolerance)) {
        fail(path, "normals", "expected unit vectors, found length " + numberText(length) + " at vertex " +
                                  std::to_string(v));
      }
    }
  }
  if (!mesh.colours.empty()) {
    if (mesh.colours.size() != mesh.positions.size()) {
      fail(path, "colours",
           "expected " + std::to_string(mesh.positions.size()) + " floats (RGB per vertex), found " +
               std::to_string(mesh.colours.size()));
    }
    for (size_t i = 0; i < mesh.colours.size(); ++i) {
      if (!(mesh.colours[i] >= 0.0f && mesh.colours[i] <= 1.0f)) {
        fail(path, "colours",
             "expected components in [0, 1], found " + numberText(mesh.colours[i]) + " at vertex " +
                 std::to_string(i / 3));
      }
    }
  }
  if (!mesh.errors.empty()) {
    if (mesh.errors.size() != vertexCount) {
      fail(path, "errors",
           "expected " + std::to_string(vertexCount) + " values (one per vertex), found " +
               std::to_string(mesh.errors.size()));
    }
    for (size_t v = 0; v < vertexCount; ++v) {
      if (!std::isfinite(mesh.errors[v])) {
        fail(path, "errors", "expected finite values, found " + numberText(mesh.errors[v]) + " at vertex " +
                                 std::to_string(v));
      }
    }
  }
}

std::vector<float> exportNormals(const ExportMesh& mesh) {
  if (!mesh.normals.empty()) return mesh.normals;
  std::vector<float> normals(mesh.positions.size());
  computeVertexNormals(mesh.positions.data(), mesh.vertexCount(), mesh.triangles, normals.data());
  return normals;
}

ExportMesh makeExportMesh(std::vector<float> positions, const std::vector<Triangle>& triangles) {
  ExportMesh mesh;
  mesh.positions = std::move(positions);
  mesh.triangles = triangles;
  mesh.normals = exportNormals(mesh);
  return mesh;
}

ExportMesh makeHeatmapExportMesh(std::vector<float> positions, const std::vector<Triangle>& triangles,
                                 std::vector<float> errors, float low, float high, ColourMap map) {
  ExportMesh mesh = makeExportMesh(std::move(positions), triangles);
  if (errors.size() != mesh.vertexCount()) {
    throw std::runtime_error("heatmap export: expected " + std::to_string(mesh.vertexCount()) +
                             " per-vertex errors, found " + std::to_string(errors.size()));
  }
  mesh.errors = std::move(errors);
  mesh.colours.resize(mesh.positions.size());
  colourise(mesh.errors.data(), mesh.errors.size(), low, high, map, mesh.colours.data());
  // The colour tables hold values a hair outside [0, 1] only through rounding; keep files strictly valid.
  for (float& c : mesh.colours) c = std::clamp(c, 0.0f, 1.0f);
  return mesh;
}

std::vector<std::string> exportCommentLines(const ExportInfo& info) {
  using export_text::oneLine;
  std::vector<std::string> lines;
  lines.push_back("generator: " + oneLine(info.generator));
  lines.push_back("name: " + oneLine(info.name));
  for (const auto& [key, value] : info.properties) lines.push_back(oneLine(key) + ": " + oneLine(value));
  for (const auto& [key, value] : info.modelMetadata) lines.push_back("model." + oneLine(key) + ": " + oneLine(value));
  return lines;
}

std::optional<double> metresPerUnit(const std::string& units) {
  struct Unit {
    const char* names[5];
    double metres;
  };
  static const Unit kUnits[] = {
      {{"mm", "millimetre", "millimetres", "millimeter", "millimeters"}, 0.001},
      {{"cm", "centimetre", "centimetres", "centimeter", "centimeters"}, 0.01},
      {{"m", "metre", "metres", "meter", "meters"}, 1.0},
      {{"in", "inch", "inches", "in.", "\""}, 0.0254},
  };
  std::string name = units;
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const Unit& unit : kUnits) {
    for (const char* spelling : unit.names) {
      if (name == spelling) return unit.metres;
    }
  }
  return std::nullopt;
}

ExportScale exportScaleFor(ExportFormat format, const std::string& dataUnits, std::optional<double> explicitScale) {
  ExportScale scale;
  if (explicitScale) {
    if (!(*explicitScale > 0) || !std::isfinite(*explicitScale)) {
      throw std::invalid_argument("scale: expected a positive number, got " + numberText(*explicitScale));
    }
    scale.factor = *explicitScale;
    scale.description = numberText(scale.factor) + " (asked for)";
    return scale;
  }
  const bool gltf = format == ExportFormat::Glb || format == ExportFormat::Gltf;
  const std::optional<double> metres = metresPerUnit(dataUnits);
  if (gltf && metres) {
    scale.factor = *metres;
    scale.description = numberText(scale.factor) + " (data in " + dataUnits + ", the file in metres, as glTF defines)";
  } else if (gltf) {
    scale.description = "1 (the data's units are unknown; written as metres unchanged)";
  } else {
    scale.description = "1 (the data's units" + (metres ? " (" + dataUnits + ")" : std::string()) +
                        "; the format has none)";
  }
  return scale;
}

void scaleCoordinates(std::vector<float>& positions, double factor) {
  if (factor == 1) return;
  for (float& value : positions) value = static_cast<float>(value * factor);
}

void exportMesh(const std::filesystem::path& path, const ExportMesh& mesh, const ExportInfo& info) {
  switch (exportFormatForPath(path)) {
    case ExportFormat::Obj: writeObjExport(path, mesh, info); return;
    case ExportFormat::Ply: writePlyExport(path, mesh, info); return;
    case ExportFormat::Glb:
    case ExportFormat::Gltf: writeGltfExport(path, mesh, info); return;
  }
}

}  // namespace n3dmm
