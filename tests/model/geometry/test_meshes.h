#pragma once
// Small meshes built in code for geometry tests: their topology is known exactly.
#include <cmath>
#include <cstdint>

#include "model/geometry/mesh.h"

namespace n3dmm::testing {

inline int32_t gridIndex(int i, int j, int columns) { return j * columns + i; }

// columns x rows vertices in the xy-plane (spacing 1, x right, y up), each quad split along the
// (i,j)-(i+1,j+1) diagonal, triangles counter-clockwise seen from +z.
inline Mesh gridMesh(int columns, int rows, float spacing = 1.0f) {
  Mesh mesh;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < columns; ++i) {
      mesh.positions.insert(mesh.positions.end(), {spacing * static_cast<float>(i), spacing * static_cast<float>(j), 0.0f});
    }
  }
  for (int j = 0; j + 1 < rows; ++j) {
    for (int i = 0; i + 1 < columns; ++i) {
      const int32_t a = gridIndex(i, j, columns), b = gridIndex(i + 1, j, columns);
      const int32_t c = gridIndex(i + 1, j + 1, columns), d = gridIndex(i, j + 1, columns);
      mesh.triangles.push_back({a, b, c});
      mesh.triangles.push_back({a, c, d});
    }
  }
  return mesh;
}

// A closed UV sphere, triangles counter-clockwise seen from outside.
inline Mesh sphereMesh(int rings, int segments, float radius, float cx = 0, float cy = 0, float cz = 0) {
  Mesh mesh;
  const double pi = 3.14159265358979323846;
  mesh.positions.insert(mesh.positions.end(), {cx, cy + radius, cz});
  for (int r = 1; r < rings; ++r) {
    const double polar = pi * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double azimuth = 2 * pi * s / segments;
      mesh.positions.insert(mesh.positions.end(),
                            {cx + radius * static_cast<float>(std::sin(polar) * std::cos(azimuth)),
                             cy + radius * static_cast<float>(std::cos(polar)),
                             cz - radius * static_cast<float>(std::sin(polar) * std::sin(azimuth))});
    }
  }
  mesh.positions.insert(mesh.positions.end(), {cx, cy - radius, cz});
  const int32_t south = static_cast<int32_t>(mesh.vertexCount() - 1);
  auto ringVertex = [&](int r, int s) { return static_cast<int32_t>(1 + (r - 1) * segments + (s % segments)); };
  for (int s = 0; s < segments; ++s) mesh.triangles.push_back({0, ringVertex(1, s), ringVertex(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      mesh.triangles.push_back({ringVertex(r, s), ringVertex(r + 1, s), ringVertex(r + 1, s + 1)});
      mesh.triangles.push_back({ringVertex(r, s), ringVertex(r + 1, s + 1), ringVertex(r, s + 1)});
    }
  }
  for (int s = 0; s < segments; ++s) {
    mesh.triangles.push_back({ringVertex(rings - 1, s), south, ringVertex(rings - 1, s + 1)});
  }
  return mesh;
}

// Appends b to a (indices shifted).
inline void appendMesh(Mesh& a, const Mesh& b) {
  const auto offset = static_cast<int32_t>(a.vertexCount());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (const Triangle& t : b.triangles) a.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

}  // namespace n3dmm::testing
