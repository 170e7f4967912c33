#pragma once
// PLY export, binary little-endian: float x y z and nx ny nz, uchar red green blue alpha when the mesh
// has colours, float quality (the raw per-vertex error) when it has errors, and uchar-int faces. MeshLab
// shows the colours and can re-map the quality to its own colour ramps.
#include <filesystem>
#include <string>

#include "model/io/export_mesh.h"

namespace n3dmm {

// The file's bytes. Colours are rounded to 8 bits (round(255 c)), alpha 255.
std::string plyExportBytes(const ExportMesh& mesh, const ExportInfo& info);

// Writes plyExportBytes atomically. Throws std::runtime_error naming the path on invalid meshes and
// write failures; no partial file is left.
void writePlyExport(const std::filesystem::path& path, const ExportMesh& mesh, const ExportInfo& info = {});

}  // namespace n3dmm
