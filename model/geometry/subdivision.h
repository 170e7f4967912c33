#pragma once
// Midpoint subdivision: every triangle becomes four, a new vertex at each edge's midpoint.
#include "model/geometry/mesh.h"

namespace n3dmm {

// Original vertices keep their indices; edge midpoints follow in order of first use by the triangles, so
// the result is deterministic. Orientation is preserved; non-manifold edges get one shared midpoint.
Mesh subdivideMidpoint(const Mesh& mesh);

}  // namespace n3dmm
