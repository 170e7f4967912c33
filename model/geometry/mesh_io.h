#pragma once
// Reading and writing single meshes: Wavefront OBJ, PLY (ASCII and binary, either endianness) and OFF.
#include <filesystem>

#include "model/geometry/mesh.h"

namespace n3dmm {

// Reads positions and faces; polygons are fan-triangulated in file order, so a mesh read twice gives
// the same triangles. Format by extension (.obj, .ply, .off, case-insensitive). Throws
// std::runtime_error naming the file, the line or element and what was expected versus found for
// unreadable, truncated or malformed files, out-of-range indices, non-finite coordinates, files
// without vertices and faces that use a vertex twice (they would break the fixed topology). Files
// without faces load as point clouds (no triangles).
Mesh readMesh(const std::filesystem::path& path);

// Writes the mesh in the format given by the extension (.obj and .off with shortest round-trip float
// digits, .ply binary little-endian), atomically (temporary file then rename); reading it back gives
// bit-identical positions and the same triangles. Throws std::runtime_error for an unknown extension,
// non-finite positions or out-of-range triangle indices.
void writeMesh(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace n3dmm
