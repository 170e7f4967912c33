#pragma once
// One mesh to hand to another program (MeshLab, Blender, a glTF viewer): positions, faces, normals and
// optionally the heatmap the explorer shows (display colours plus the raw per-vertex error). The format
// follows the file's extension: .obj, .ply, .glb or .gltf (+ .bin). Every writer is atomic: an
// unwritable path or a full disk throws and leaves neither a partial file nor a temporary one.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/core/colour_map.h"
#include "model/geometry/mesh.h"

namespace n3dmm {

struct ExportMesh {
  std::vector<float> positions;     // V * 3, finite
  std::vector<Triangle> triangles;  // counter-clockwise seen from outside, indices < V
  std::vector<float> normals;       // V * 3 unit vectors; empty: computed from positions and triangles
  std::vector<float> colours;       // V * 3 display (sRGB) colours in [0, 1]; empty: no colours
  std::vector<float> errors;        // V raw per-vertex values (error in data units); empty: none

  size_t vertexCount() const { return positions.size() / 3; }
};

// What goes into the file besides the geometry: the generator name (glTF asset.generator, a comment in
// OBJ and PLY), a name for the mesh and node, and ordered key/value properties of the export (model
// file, source of the code, the code itself, colour map and range) and of the model (the checkpoint's
// metadata). glTF: asset.extras holds the properties and, under "model", the model metadata; OBJ and
// PLY: one comment line each ("key: value", model metadata as "model.key: value").
struct ExportInfo {
  std::string generator = "n3dmm";
  std::string name = "n3dmm mesh";
  std::vector<std::pair<std::string, std::string>> properties;
  std::vector<std::pair<std::string, std::string>> modelMetadata;
};

// Every comment line of OBJ and PLY headers, without the comment marker: "generator: ...", "name: ...",
// the properties and the model metadata, each on one line (line breaks become spaces).
std::vector<std::string> exportCommentLines(const ExportInfo& info);

enum class ExportFormat { Obj, Ply, Glb, Gltf };

// The format of a path's extension (case-insensitive .obj, .ply, .glb, .gltf); throws
// std::runtime_error naming the path and the supported extensions otherwise.
ExportFormat exportFormatForPath(const std::filesystem::path& path);

// The lower-case extension of a format, with its dot (".glb").
const char* exportFormatExtension(ExportFormat format);

// Metres per unit for the unit names data folders and model files use ("mm", "millimetres", "cm", "m",
// "metres", "in", "inches" and their spellings); nullopt for anything else, "units" (unknown) included.
std::optional<double> metresPerUnit(const std::string& units);

// The factor from data coordinates to a file's, and what it means.
struct ExportScale {
  double factor = 1;        // file coordinates = data coordinates x factor
  std::string description;  // "0.001 (data in mm, the file in metres, as glTF defines)"
};

// explicitScale when given (> 0); else glTF, which is in metres by definition, gets metresPerUnit of the
// data's units (1 when they are unknown), and OBJ and PLY, which have no unit, keep the data's (1).
ExportScale exportScaleFor(ExportFormat format, const std::string& dataUnits, std::optional<double> explicitScale);

// Multiplies coordinates by factor (normals and raw errors are left to keep theirs: errors stay in data
// units, and the scale goes into the file's properties as "scale").
void scaleCoordinates(std::vector<float>& positions, double factor);

// Checks sizes, finiteness, index range, colour range and normal length; throws std::runtime_error
// "<path>: <field>: expected ..., found ..." for the first problem.
void validateExportMesh(const ExportMesh& mesh, const std::filesystem::path& path);

// mesh.normals when given, else the smooth vertex normals of the positions.
std::vector<float> exportNormals(const ExportMesh& mesh);

// A mesh in the given topology with its normals; with errors (V values) also the heatmap colours of
// those errors mapped from [low, high] through map, as the explorer shows them.
ExportMesh makeExportMesh(std::vector<float> positions, const std::vector<Triangle>& triangles);
ExportMesh makeHeatmapExportMesh(std::vector<float> positions, const std::vector<Triangle>& triangles,
                                 std::vector<float> errors, float low, float high, ColourMap map);

// Writes the mesh in the format of path's extension (see exportFormatForPath). For .gltf the buffer
// goes to a .bin beside it (same stem). Throws std::runtime_error naming the file on any failure.
void exportMesh(const std::filesystem::path& path, const ExportMesh& mesh, const ExportInfo& info = {});

}  // namespace n3dmm
