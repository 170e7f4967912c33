#include "model/geometry/vertex_normals.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace n3dmm {

void computeVertexNormals(const float* positions, size_t vertexCount, const std::vector<Triangle>& triangles,
                          float* normals) {
  std::fill(normals, normals + 3 * vertexCount, 0.0f);
  for (size_t t = 0; t < triangles.size(); ++t) {
    const Triangle& triangle = triangles[t];
    for (int32_t index : triangle) {
      if (index < 0 || static_cast<size_t>(index) >= vertexCount) {
        throw std::runtime_error("computeVertexNormals: triangle " + std::to_string(t) +
                                 " has vertex index " + std::to_string(index) +
                                 ", expected an index below the vertex count " + std::to_string(vertexCount));
      }
    }
    const float* a = positions + 3 * static_cast<size_t>(triangle[0]);
    const float* b = positions + 3 * static_cast<size_t>(triangle[1]);
    const float* c = positions + 3 * static_cast<size_t>(triangle[2]);
    const float e1x = b[0] - a[0], e1y = b[1] - a[1], e1z = b[2] - a[2];
    const float e2x = c[0] - a[0], e2y = c[1] - a[1], e2z = c[2] - a[2];
    const float nx = e1y * e2z - e1z * e2y;
    const float ny = e1z * e2x - e1x * e2z;
    const float nz = e1x * e2y - e1y * e2x;
    for (int32_t index : triangle) {
      float* n = normals + 3 * static_cast<size_t>(index);
      n[0] += nx;
      n[1] += ny;
      n[2] += nz;
    }
  }
  for (size_t v = 0; v < vertexCount; ++v) {
    float* n = normals + 3 * v;
    const float lengthSquared = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    // Also catches a sum that overflowed or came from non-finite positions: never hand NaN to a shader.
    if (!(lengthSquared > 0.0f) || !std::isfinite(lengthSquared)) {
      n[0] = 0.0f;
      n[1] = 0.0f;
      n[2] = 1.0f;
      continue;
    }
    const float inverseLength = 1.0f / std::sqrt(lengthSquared);
    n[0] *= inverseLength;
    n[1] *= inverseLength;
    n[2] *= inverseLength;
  }
}

std::vector<float> computeVertexNormals(const Mesh& mesh) {
  std::vector<float> normals(mesh.vertexCount() * 3);
  computeVertexNormals(mesh.positions.data(), mesh.vertexCount(), mesh.triangles, normals.data());
  return normals;
}

}  // namespace n3dmm
