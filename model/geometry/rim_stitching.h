#pragma once
// Opens a hole with a prescribed rim in a closed-looking triangle mesh: the triangles over a region are
// cut away and the cut's ragged boundary is joined to the rim (a closed loop of new vertices placed exactly
// where the hole's edge should be) by a strip of triangles. The strip's triangles are poorly shaped; the
// isotropic remesher, with the rim's vertices locked, makes them good.
#include <cstdint>
#include <functional>
#include <vector>

#include "model/geometry/mesh.h"
#include "model/geometry/vec3d.h"

namespace n3dmm {

struct EditableMesh {
  std::vector<Vec3d> positions;
  std::vector<Triangle> triangles;  // counter-clockwise seen from outside
};

// Removes every triangle with a vertex for which `cut` holds (and any left hanging by a corner), appends
// the rim's points as new vertices and stitches the cut's boundary to them. Vertex indices stay as they
// were (the cut's vertices are left unused, for dropUnusedVertices once all holes are open). `outward` is
// roughly the surface's outward normal over the region (it orders the loops). The rim must lie inside the
// cut. Returns the rim's vertex indices in rim order. Throws std::logic_error when the cut does not leave one
// simple boundary loop (the region must be a disc on the surface).
std::vector<int32_t> openHoleAlongRim(EditableMesh& mesh, const std::function<bool(Vec3d)>& cut,
                                      const std::vector<Vec3d>& rim, Vec3d outward);

// Drops vertices no triangle uses and renumbers the triangles. Returns the old -> new index map (-1 for
// dropped vertices).
std::vector<int32_t> dropUnusedVertices(EditableMesh& mesh);

// Boundary loops, each in the direction of its triangles' edges (the surface on the left, seen from
// outside). Throws std::logic_error for a pinched boundary (a vertex on two boundary fans).
std::vector<std::vector<int32_t>> boundaryLoops(size_t vertexCount, const std::vector<Triangle>& triangles);

}  // namespace n3dmm
