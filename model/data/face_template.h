#pragma once
// The fixed template of the synthetic faces: a face surface (forehead to under the chin, ear to ear) with two
// eye openings and a mouth slit, followed by two eyeballs sitting in the openings behind the lids.
// Millimetres; y up, the face looks along +z, +x is the subject's left, origin near the head centre.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "model/geometry/mesh.h"

namespace n3dmm {

// Double-precision 3-vector for building and placing the synthetic faces.
struct Vec3d {
  double x = 0, y = 0, z = 0;
};
inline Vec3d operator+(Vec3d a, Vec3d b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3d operator-(Vec3d a, Vec3d b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3d operator*(Vec3d a, double s) {
  return {a.x * s, a.y * s, a.z * s};
}
inline double dot(Vec3d a, Vec3d b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3d cross(Vec3d a, Vec3d b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(Vec3d a) {
  return std::sqrt(dot(a, a));
}
inline Vec3d normalized(Vec3d a) {
  return a * (1.0 / length(a));
}

// Eye index 0 is the subject's left eye (+x), 1 the right eye (-x).
struct FaceTemplate {
  Mesh mesh;
  size_t faceVertexCount = 0;                  // the face surface's vertices come first (component 0)
  std::array<size_t, 2> eyeballFirstVertex{};  // then each eyeball's vertices (components 1 and 2)
  size_t eyeballVertexCount = 0;
  std::array<Vec3d, 2> eyeCentres{};
  double eyeballRadius = 0;  // without the cornea's bulge
  double corneaBulge = 0;    // how far the cornea's apex stands out of the eyeball
  // The eyelids lie on a surface of revolution about the horizontal axis through each eye centre, so that
  // rotating a lid about that axis keeps it on the surface, outside the eyeball.
  // Rims run from the medial corner to the lateral corner; both rims of an eye share the two corners.
  std::array<std::vector<int32_t>, 2> upperLidRims, lowerLidRims;
  // Lip lines run from the right mouth corner (-x) to the left one; both share the corners. The lower line
  // holds the copies of the slit's vertices used by the lower lip's triangles.
  std::vector<int32_t> upperLipLine, lowerLipLine;
  Vec3d surfaceCentre;          // the face surface is star-shaped from here and faces away
  Vec3d jawHinge;               // a point on the jaw's rotation axis, which is parallel to x
  Vec3d mouthCentre;            // midpoint of the closed lips
  int32_t chinVertex = -1;      // most anterior point of the chin (pogonion)
  int32_t foreheadVertex = -1;  // mid-forehead, well above the brows
  int32_t noseTipVertex = -1;   // most anterior point of the nose (pronasale)
};

// Builds the template; deterministic, a few tens of milliseconds.
FaceTemplate buildFaceTemplate();

}  // namespace n3dmm
