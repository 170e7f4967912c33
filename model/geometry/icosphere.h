#pragma once
// The subdivided icosahedron on the unit sphere: the eyeballs and the starting meshes the head template is
// remeshed from.
#include <vector>

#include "model/geometry/mesh.h"
#include "model/geometry/vec3d.h"

namespace n3dmm {

struct UnitIcosphere {
  std::vector<Vec3d> vertices;      // unit length; level 0 has 12, each level about four times as many
  std::vector<Triangle> triangles;  // counter-clockwise seen from outside
};

// Subdivision `level` (level 2: 162 vertices, 4: 2562), rotated so that one vertex lies on +z (the cornea's
// apex on an eyeball).
UnitIcosphere unitIcosphere(int level);

}  // namespace n3dmm
