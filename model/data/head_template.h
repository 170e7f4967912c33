#pragma once
// The fixed template of the synthetic heads: one surface (scalp, face, ears and neck, with the mouth cavity
// stitched to the lips), then two eyeballs sitting in the eye openings behind the lids.
// Millimetres; y up, the face looks along +z, +x is the subject's left. Eye 0 is the left eye (+x).
//
// The surface is remeshed isotropically on smooth reference surfaces (head_shape.h) with a sizing field that
// is finest at the lids and lips and coarsest on the scalp and neck. Its open rims are the bottom of the
// neck and the two eye openings; at the mouth the lips meet along the lip line at rest, the upper and lower
// lip lines being separate vertices at the same places (shared at the corners), so that opening the jaw
// parts them and shows the cavity behind.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "model/geometry/mesh.h"
#include "model/geometry/vec3d.h"

namespace n3dmm {

struct HeadTemplate {
  Mesh mesh;
  // Vertex ranges, in this order: skin, mouth cavity (together component 0), left eyeball, right eyeball.
  size_t skinVertexCount = 0;
  size_t cavityFirstVertex = 0, cavityVertexCount = 0;
  std::array<size_t, 2> eyeballFirstVertex{};
  size_t eyeballVertexCount = 0;
  size_t surfaceVertexCount() const { return skinVertexCount + cavityVertexCount; }
  bool isCavity(size_t v) const {
    return v >= cavityFirstVertex && v < cavityFirstVertex + cavityVertexCount;
  }
  // Which eyeball a vertex belongs to, or -1.
  int eyeballOf(size_t v) const {
    for (int eye = 0; eye < 2; ++eye) {
      if (v >= eyeballFirstVertex[eye] && v < eyeballFirstVertex[eye] + eyeballVertexCount) return eye;
    }
    return -1;
  }

  std::array<Vec3d, 2> eyeCentres{};
  double eyeballRadius = 0;  // without the cornea's bulge
  double corneaBulge = 0;    // how far the cornea's apex stands out of the eyeball
  // Lid rims run from the medial corner to the lateral one; both rims of an eye share the two corners.
  std::array<std::vector<int32_t>, 2> upperLidRims, lowerLidRims;
  // Lip lines run from the right mouth corner (-x) to the left one and share the corners; at rest both lie
  // on the lip line, vertex for vertex.
  std::vector<int32_t> upperLipLine, lowerLipLine;
  std::vector<int32_t> neckRim;  // the open rim at the bottom of the neck
  Vec3d jawHinge;                // a point on the jaw's rotation axis, which is parallel to x
  Vec3d mouthCentre;             // midpoint of the closed lips
  Vec3d cavityCentre;            // the mouth cavity is star-shaped from here
  int32_t chinVertex = -1;       // most anterior point of the chin (pogonion)
  int32_t foreheadVertex = -1;   // mid-forehead, well above the brows
  int32_t noseTipVertex = -1;    // most anterior point of the nose (pronasale)
  int32_t vertexTopVertex = -1;  // top of the head
  std::array<int32_t, 2> earTipVertices{-1, -1};  // the most lateral point of each ear
};

// The edge length the template aims for at a point on the head (millimetres).
double headTargetEdgeLength(Vec3d p);

// Builds the template; deterministic (the same vertices bit for bit on every run), about a second.
HeadTemplate buildHeadTemplate();

}  // namespace n3dmm
