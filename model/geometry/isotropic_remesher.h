#pragma once
// Isotropic remeshing after Botsch and Kobbelt (2004), with a target edge length that varies over the
// surface: long edges split, short ones collapse, flips even out valences, and tangential relaxation spreads
// the vertices, every moved vertex projected back onto a smooth reference surface. The result has
// well-shaped triangles graded by the sizing field and no trace of the input's layout.
//
// Locked vertices keep their positions and are never removed: rims sampled in advance, seams shared with
// another piece. Boundary edges are kept as they are, so a boundary should be made of locked vertices.
#include <cstdint>
#include <functional>
#include <vector>

#include "model/geometry/mesh.h"
#include "model/geometry/vec3d.h"

namespace n3dmm {

struct RemeshOptions {
  std::function<Vec3d(Vec3d)> project;            // a point near the surface -> the nearest surface point
  std::function<double(Vec3d)> targetEdgeLength;  // the wanted edge length at a surface point, > 0
  // Optional: pairs of locked vertices (by input index) that must not share an edge, for seams whose two
  // sides are moved together afterwards (an edge between partners would become degenerate). Such edges
  // are split and never created.
  std::function<bool(int32_t, int32_t)> keepApart;
  int iterations = 12;
  int relaxationsPerIteration = 2;
  int finalPasses = 8;  // angle-improving flips and relaxation once the vertex count has settled
};

struct RemeshedSurface {
  std::vector<Vec3d> positions;
  std::vector<Triangle> triangles;    // oriented as the input's
  std::vector<int32_t> lockedSource;  // per vertex: its index in the input when locked, else -1
};

// Remeshes a manifold, consistently oriented triangle mesh. Deterministic: the same input gives the same
// output bit for bit. Throws std::invalid_argument naming the problem when the sizes disagree or a
// triangle cannot be added (out of range, non-manifold, inconsistently oriented).
RemeshedSurface remeshIsotropically(const std::vector<Vec3d>& positions,
                                    const std::vector<Triangle>& triangles, const std::vector<bool>& locked,
                                    const RemeshOptions& options);

}  // namespace n3dmm
