#pragma once
// Reading and writing single meshes: Wavefront OBJ, PLY (ASCII and binary, either endianness) and OFF.
#include <filesystem>
#include <string>
#include <vector>

#include "model/geometry/mesh.h"

namespace n3dmm {

// Reads positions and faces; polygons are fan-triangulated in file order, so a mesh read twice gives
// the same triangles. Format by extension (.obj, .ply, .off, case-insensitive). Throws
// std::runtime_error naming the file, the line or element and what was expected versus found for
// unreadable, truncated or malformed files, out-of-range indices, non-finite coordinates, files
// without vertices and faces that use a vertex twice (they would break the fixed topology). Files
// without faces load as point clouds (no triangles).
Mesh readMesh(const std::filesystem::path& path);

// What an OBJ holds beside positions and faces. With normals (V * 3) every face is "f a//a b//b c//c" in
// smoothing group 1 (viewers shade faces outside any group flat, whatever the normals say); with colours
// (V * 3, 0-1) the vertices are "v x y z r g b", the extension MeshLab, Blender and OpenMesh read.
struct ObjExtras {
  std::vector<std::string> comments;  // one "# " line each, before everything else
  std::string objectName;             // "o" line; none when empty
  const std::vector<float>* normals = nullptr;
  const std::vector<float>* colours = nullptr;
};
// The text of an OBJ file (1-based indices, floats in their shortest round-trip digits). The caller vouches
// for the sizes and index range.
std::string objFileText(const std::vector<float>& positions, const std::vector<Triangle>& triangles,
                        const ObjExtras& extras);

// Writes the mesh in the format given by the extension (.obj and .off with shortest round-trip float
// digits, .ply binary little-endian), atomically (temporary file then rename); reading it back gives
// bit-identical positions and the same triangles. Throws std::runtime_error for an unknown extension,
// non-finite positions or out-of-range triangle indices.
void writeMesh(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace n3dmm
