#pragma once
// Quadric-error edge collapse (Garland-Heckbert) that keeps a subset of the input vertices.
#include <cstdint>
#include <vector>

#include "model/geometry/mesh.h"

namespace n3dmm {

struct DecimationResult {
  std::vector<int32_t> keptVertices;  // ascending indices into the input mesh
  std::vector<Triangle> triangles;    // the coarse connectivity, indexing keptVertices' positions
};

// Collapses edges onto one of their endpoints (half-edge collapse, as COMA's decimator) in order of
// quadric error until every connected component holds about 1/factor of its vertices. Unlike COMA's,
// each component is decimated to its own share and never below min(its size, minimumPerComponent), so
// small parts (eyeballs) survive every level. Works on non-manifold input (edges in 3+ triangles) and
// open boundaries (boundary edges get constraint planes); collapses that flip a triangle or pinch the
// surface are refused while other candidates remain. Deterministic: ties break by vertex index.
// componentOfVertex labels each input vertex; vertices without triangles are always kept.
DecimationResult decimateByQuadricError(const Mesh& mesh, const std::vector<int32_t>& componentOfVertex,
                                        int factor, int minimumPerComponent = 4);

}  // namespace n3dmm
