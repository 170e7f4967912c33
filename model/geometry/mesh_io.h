#pragma once
// Reading and writing single meshes: Wavefront OBJ, PLY (ASCII and binary, either endianness) and OFF.
#include <filesystem>

#include "model/geometry/mesh.h"

namespace n3dmm {

// Reads positions and faces; polygons are fan-triangulated in file order, so a mesh read twice gives
// the same triangles. Format by extension (.obj, .ply, .off, case-insensitive). Throws
// std::runtime_error naming the file, the line or element and what was expected versus found for
// unreadable, truncated or malformed files, out-of-range indices and non-finite coordinates.
Mesh readMesh(const std::filesystem::path& path);

// Writes the mesh in the format given by the extension (.obj, .ply binary little-endian, .off),
// atomically (temporary file then rename).
void writeMesh(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace n3dmm
