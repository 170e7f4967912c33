#pragma once
// Smooth per-vertex normals for shading. Recomputed after every decode in the explorer, so it is a
// single pass over the triangles with no allocation.
#include <cstddef>
#include <vector>

#include "model/geometry/mesh.h"

namespace n3dmm {

// Writes one unit normal per vertex (vertexCount * 3 floats) into normals: the normalised sum of the
// unnormalised face normals (cross products, twice the triangle area) of the triangles around it, so
// large triangles weigh more than slivers. Triangles are counter-clockwise seen from outside. Vertices
// in no triangle, or only in degenerate ones, get (0, 0, 1) so that shaders never normalise zero.
// Throws std::runtime_error naming the triangle when an index is outside [0, vertexCount).
void computeVertexNormals(const float* positions, size_t vertexCount, const std::vector<Triangle>& triangles,
                          float* normals);

// The same for a whole mesh, returned as vertexCount() * 3 floats.
std::vector<float> computeVertexNormals(const Mesh& mesh);

}  // namespace n3dmm
