#pragma once
// Wavefront OBJ export: positions, normals and faces; colours as "v x y z r g b" (0-1 floats), the
// extension MeshLab, Blender and OpenMesh read.
#include <filesystem>
#include <string>

#include "model/io/export_mesh.h"

namespace n3dmm {

// The file's text: a comment header (generator, name, properties), "v" lines (with colours when the
// mesh has them), "vn" lines, smoothing group 1 ("s 1") and "f a//a b//b c//c" faces (1-based). Floats use
// the shortest digits that read back to the same float.
std::string objExportText(const ExportMesh& mesh, const ExportInfo& info);

// Writes objExportText atomically. Throws std::runtime_error naming the path on invalid meshes and
// write failures; no partial file is left.
void writeObjExport(const std::filesystem::path& path, const ExportMesh& mesh, const ExportInfo& info = {});

}  // namespace n3dmm
