#pragma once
// The multi-resolution hierarchy of a template: decimated levels with sparse down- and up-sampling.
#include <cstdint>
#include <vector>

#include "model/geometry/mesh.h"
#include "model/geometry/sparse_matrix.h"

namespace n3dmm {

struct HierarchyLevel {
  Mesh mesh;                               // positions are the template's at the kept vertices
  std::vector<int32_t> componentOfVertex;  // the template component each vertex belongs to
};

struct MeshHierarchy {
  std::vector<HierarchyLevel> levels;                // levels[0] is the template itself
  std::vector<std::vector<int32_t>> keptVertices;    // keptVertices[i][j]: level-i index of level-(i+1) vertex j
  std::vector<SparseMatrix> down;                    // down[i]: V(i+1) x V(i), one 1 per row (selects kept)
  std::vector<SparseMatrix> up;                      // up[i]: V(i) x V(i+1), barycentric rows (<= 3 weights)
  int32_t componentCount = 0;
};

// Builds one level per factor by quadric-error edge collapse (keeping about 1/factor of each component's
// vertices), D as a selection of the kept vertices, and U placing every finer vertex by barycentric
// coordinates on its nearest coarser triangle of the same component (kept vertices map to themselves).
// Deterministic: the same template gives the same hierarchy bit for bit. Throws std::invalid_argument
// for factors < 1 and triangles with repeated or out-of-range indices.
MeshHierarchy buildMeshHierarchy(const Mesh& templateMesh, const std::vector<int>& factors);

// D: the coarse x fine matrix that selects the kept vertices (one weight of 1 per row). Model files store only
// the kept vertices and rebuild it with this.
SparseMatrix selectionMatrix(const std::vector<int32_t>& kept, size_t fineCount);

// The triangles of hierarchy level `level` (0: the template's) in the template's vertex numbering: every
// coarse vertex is a kept template vertex, so the coarse surface can be drawn over a decoded full mesh (the
// explorer's lighter mesh while dragging). Throws std::out_of_range for a level the hierarchy lacks.
std::vector<Triangle> surfaceAtLevel(const MeshHierarchy& hierarchy, size_t level);
// The surface of the finest coarse level with at most maxTriangles triangles, in the template's numbering;
// empty when the template has no more than that already, or no level is that light.
std::vector<Triangle> lighterSurface(const MeshHierarchy& hierarchy, size_t maxTriangles);

}  // namespace n3dmm
