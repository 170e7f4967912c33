#include "model/data/head_template.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "model/core/random.h"
#include "model/data/head_shape.h"
#include "model/data/smooth_falloff.h"
#include "model/geometry/icosphere.h"
#include "model/geometry/isotropic_remesher.h"
#include "model/geometry/rim_stitching.h"

namespace n3dmm {
namespace {

// [SECTION] sizing: finest at the lids and lips, then the nose and ears, the face, coarsest behind.
constexpr double kScalpEdge = 9.5, kFaceEdge = 5.5, kEyeEdge = 2.3, kLipEdge = 2.0;
constexpr double kNoseEdge = 3.2, kEarEdge = 3.1, kCavityEdge = 4.5;
// How fast the size may grow away from a feature (mm per mm): gentle enough for triangles to stay well
// shaped across the change.
constexpr double kGrading = 0.25;
constexpr uint64_t kShakeSeed = 0x5EAC0DEull;
constexpr double kShake = 1.0;  // mm, about a third of the starting mesh's edge

double distanceToSegment(Vec3d p, Vec3d a, Vec3d b) {
  const Vec3d ab = b - a;
  const double t = clamp01(dot(p - a, ab) / dot(ab, ab));
  return length(p - (a + ab * t));
}

// [SECTION] rims, sampled at the sizing field's edge length.
std::vector<Vec3d> neckRimPoints(const HeadShape& shape) {
  constexpr double kPi = 3.14159265358979323846;
  const int count = static_cast<int>(std::lround(2 * kPi * 56 / kScalpEdge));
  std::vector<Vec3d> points;
  for (int k = 0; k < count; ++k) points.push_back(shape.neckRimPoint(2 * kPi * k / count));
  return points;
}

int segmentsFor(double length, double edge) {
  return std::max(4, static_cast<int>(std::lround(length / edge)));
}

// Upper rim medial -> lateral, then the lower rim lateral -> medial without the shared corners.
std::vector<Vec3d> eyeRimPoints(int eye, int& upperSegments, int& lowerSegments) {
  auto arc = [&](bool upper) {
    double total = 0;
    for (int k = 1; k <= 100; ++k) {
      total += length(HeadShape::lidRimPoint(eye, upper, k / 100.0) -
                      HeadShape::lidRimPoint(eye, upper, (k - 1) / 100.0));
    }
    return total;
  };
  upperSegments = segmentsFor(arc(true), kEyeEdge);
  lowerSegments = segmentsFor(arc(false), kEyeEdge);
  std::vector<Vec3d> points;
  for (int k = 0; k <= upperSegments; ++k)
    points.push_back(HeadShape::lidRimPoint(eye, true, static_cast<double>(k) / upperSegments));
  for (int k = lowerSegments - 1; k >= 1; --k)
    points.push_back(HeadShape::lidRimPoint(eye, false, static_cast<double>(k) / lowerSegments));
  return points;
}

// Upper lip line right corner -> left corner, then the lower one back without the corners; both sampled
// at the same x, so that closing the lips puts each upper vertex onto its lower partner.
std::vector<Vec3d> lipRimPoints(const HeadShape& shape, int segments) {
  const double w = HeadShape::mouthHalfWidth();
  std::vector<Vec3d> points;
  // Slightly closer towards the corners, where the line bends back around the dental arch.
  auto xAt = [&](int k) {
    const double u = 2.0 * k / segments - 1;
    return w * (0.85 * u + 0.15 * std::sin(1.5707963267948966 * u));
  };
  for (int k = 0; k <= segments; ++k) points.push_back(shape.lipRimPoint(true, xAt(k)));
  for (int k = segments - 1; k >= 1; --k) points.push_back(shape.lipRimPoint(false, xAt(k)));
  return points;
}

// [SECTION] pieces
struct Piece {
  RemeshedSurface surface;
  std::map<int32_t, int32_t> lockedOutput;  // input index of a locked vertex -> output index
};

Piece remeshPiece(const EditableMesh& mesh, const std::vector<bool>& locked,
                  std::function<Vec3d(Vec3d)> project, std::function<double(Vec3d)> targetEdgeLength,
                  std::function<bool(int32_t, int32_t)> keepApart = {}) {
  RemeshOptions options;
  options.keepApart = std::move(keepApart);
  options.project = std::move(project);
  options.targetEdgeLength = std::move(targetEdgeLength);
  // The starting mesh is an icosphere's regular lattice; shaken up first (by a fixed stream), it leaves
  // no rows of aligned edges behind.
  std::vector<Vec3d> shaken = mesh.positions;
  Random random(kShakeSeed);
  for (size_t v = 0; v < shaken.size(); ++v) {
    const Vec3d offset{random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)};
    if (!locked[v]) shaken[v] = options.project(shaken[v] + offset * kShake);
  }
  Piece piece{remeshIsotropically(shaken, mesh.triangles, locked, options), {}};
  for (size_t v = 0; v < piece.surface.lockedSource.size(); ++v) {
    if (piece.surface.lockedSource[v] >= 0)
      piece.lockedOutput[piece.surface.lockedSource[v]] = static_cast<int32_t>(v);
  }
  return piece;
}

// The skin: a sphere of directions laid on the skin, opened at the neck, the eyes and the parted lips.
struct SkinRims {
  std::vector<int32_t> neck, lips;
  std::array<std::vector<int32_t>, 2> eyes;
  std::array<int, 2> eyeUpperSegments{}, eyeLowerSegments{};
  int lipSegments = 0;
};

EditableMesh openSkin(const HeadShape& shape, SkinRims& rims) {
  const UnitIcosphere sphere = unitIcosphere(5);
  EditableMesh mesh;
  for (const Vec3d& d : sphere.vertices) mesh.positions.push_back(shape.skinPoint(d));
  mesh.triangles = sphere.triangles;
  const double neckCut = HeadShape::neckBottomY() + 8;
  rims.neck =
      openHoleAlongRim(mesh, [&](Vec3d p) { return p.y < neckCut; }, neckRimPoints(shape), {0, -1, 0});
  for (int eye = 0; eye < 2; ++eye) {
    const std::vector<Vec3d> points =
        eyeRimPoints(eye, rims.eyeUpperSegments[eye], rims.eyeLowerSegments[eye]);
    rims.eyes[eye] = openHoleAlongRim(mesh, [&](Vec3d p) { return HeadShape::insideEyeOpening(eye, p, 2.5); },
                                      points, {0, 0, 1});
  }
  const double w = HeadShape::mouthHalfWidth();
  rims.lipSegments = segmentsFor(2.2 * w, kLipEdge);
  auto inMouth = [&](Vec3d p) {
    return p.z > 60 && std::abs(p.x) < w + 3 &&
           std::abs(p.y - HeadShape::lipLineY(p.x)) < HeadShape::lipGap(std::min(std::abs(p.x), w)) + 2.5;
  };
  rims.lips = openHoleAlongRim(mesh, inMouth, lipRimPoints(shape, rims.lipSegments), {0, 0, 1});
  const std::vector<int32_t> renumbered = dropUnusedVertices(mesh);
  for (auto* rim : {&rims.neck, &rims.lips, &rims.eyes[0], &rims.eyes[1]}) {
    for (int32_t& v : *rim) v = renumbered[v];
  }
  return mesh;
}

// The cavity: a sphere of directions about the cavity centre laid on the pocket, faces turned to look into
// it, opened at the front and stitched to the lips' rim.
EditableMesh openCavity(const MouthCavityShape& cavity, const std::vector<Vec3d>& lipRim,
                        std::vector<int32_t>& rim) {
  constexpr double kDegree = 3.14159265358979323846 / 180;
  const UnitIcosphere sphere = unitIcosphere(3);
  EditableMesh mesh;
  for (const Vec3d& d : sphere.vertices)
    mesh.positions.push_back(cavity.cavityCentre() + d * cavity.radius(d));
  for (const Triangle& t : sphere.triangles) mesh.triangles.push_back({t[0], t[2], t[1]});
  const Vec3d centre = cavity.cavityCentre();
  // Everything within a few degrees of the rim's directions: a thin band about the lip line.
  std::vector<Vec3d> rimDirections;
  for (const Vec3d& p : lipRim) rimDirections.push_back(normalized(p - centre));
  auto inOpening = [&](Vec3d p) {
    const Vec3d d = normalized(p - centre);
    for (const Vec3d& r : rimDirections) {
      if (dot(d, r) > std::cos(20 * kDegree)) return true;
    }
    return false;
  };
  rim = openHoleAlongRim(mesh, inOpening, lipRim, {0, 0, -1});
  const std::vector<int32_t> renumbered = dropUnusedVertices(mesh);
  for (int32_t& v : rim) v = renumbered[v];
  return mesh;
}

// [SECTION] eyeballs: a sphere with a cornea's cap, fine at the front where it shows.
double eyeballSurfaceRadius(Vec3d n) {
  const double angle = std::acos(std::max(-1.0, std::min(1.0, n.z)));
  const double cap = HeadShape::corneaAngle();
  if (angle >= cap) return HeadShape::eyeballRadius();
  const double s = 1 - (angle / cap) * (angle / cap);
  return HeadShape::eyeballRadius() + HeadShape::corneaBulge() * s * s * s;
}

RemeshedSurface unitEyeball() {
  const UnitIcosphere sphere = unitIcosphere(3);
  RemeshOptions options;
  options.project = [](Vec3d p) {
    const Vec3d n = normalized(p);
    return n * eyeballSurfaceRadius(n);
  };
  options.targetEdgeLength = [](Vec3d p) { return 2.0 + 3.0 * smoothstep(0.6, -0.4, normalized(p).z); };
  std::vector<Vec3d> positions;
  for (const Vec3d& d : sphere.vertices) positions.push_back(options.project(d));
  return remeshIsotropically(positions, sphere.triangles, std::vector<bool>(positions.size(), false),
                             options);
}

void appendPosition(Mesh& mesh, Vec3d p) {
  mesh.positions.push_back(static_cast<float>(p.x));
  mesh.positions.push_back(static_cast<float>(p.y));
  mesh.positions.push_back(static_cast<float>(p.z));
}

// [SECTION] landmarks
void findLandmarks(const std::vector<Vec3d>& skin, HeadTemplate& result) {
  double bestChin = -1e30, bestForehead = 1e30, bestNose = -1e30, bestTop = -1e30;
  std::array<double, 2> bestEar{-1e30, -1e30};
  for (size_t i = 0; i < skin.size(); ++i) {
    const Vec3d& p = skin[i];
    const auto index = static_cast<int32_t>(i);
    if (p.z > bestNose) bestNose = p.z, result.noseTipVertex = index;
    if (p.y > bestTop) bestTop = p.y, result.vertexTopVertex = index;
    if (std::abs(p.y) < 40) {
      const int side = p.x > 0 ? 0 : 1;
      if (std::abs(p.x) > bestEar[side]) bestEar[side] = std::abs(p.x), result.earTipVertices[side] = index;
    }
    if (std::abs(p.x) > 2 || p.z < 40) continue;
    if (p.y < -75 && p.y > -110 && p.z > bestChin) bestChin = p.z, result.chinVertex = index;
    if (std::abs(p.y - 60) < bestForehead) bestForehead = std::abs(p.y - 60), result.foreheadVertex = index;
  }
}

// Brings the parted lips together: each side of the mouth moves by half the parting towards the other,
// fading over a few millimetres, so that every upper lip-line vertex lands on its lower partner.
void closeLips(const HeadShape& shape, std::vector<Vec3d>& positions, const std::vector<int>& lipSide) {
  const double w = HeadShape::mouthHalfWidth();
  for (size_t v = 0; v < positions.size(); ++v) {
    Vec3d& p = positions[v];
    if (p.z < shape.mouthCentre().z - 45 || std::abs(p.x) > w) continue;
    const double gap = HeadShape::lipGap(p.x);
    const double offset = p.y - HeadShape::lipLineY(p.x);
    const double fade = 1 - smoothstep(0, 5, std::abs(offset) - gap);
    if (fade <= 0 || gap <= 0) continue;
    const bool upper = lipSide[v] != 0 ? lipSide[v] > 0 : offset > 0;
    const Vec3d here = shape.lipRimPoint(upper, p.x), there = shape.lipRimPoint(!upper, p.x);
    p = p + (there - here) * (0.5 * fade);
  }
}

}  // namespace

double headTargetEdgeLength(Vec3d p) {
  double h = std::min(kScalpEdge, kFaceEdge + kGrading * std::max(0.0, 62 - p.z));
  for (int eye = 0; eye < 2; ++eye) {
    h = std::min(h, kEyeEdge + kGrading * std::max(0.0, length(p - HeadShape::eyeCentre(eye)) - 17));
  }
  const Vec3d mouth{0, HeadShape::lipLineY(0), 95};
  const double mouthDistance = length(Vec3d{(p.x - mouth.x) / 2.0, p.y - mouth.y, (p.z - mouth.z) / 1.5});
  h = std::min(h, kLipEdge + kGrading * std::max(0.0, mouthDistance - 9));
  h = std::min(h,
               kNoseEdge + kGrading * std::max(0.0, distanceToSegment(p, {0, 22, 92}, {0, -24, 108}) - 12));
  for (double side : {1.0, -1.0}) {
    h = std::min(h, kEarEdge + kGrading * std::max(0.0, length(p - Vec3d{side * 78, 2, -20}) - 30));
  }
  return h;
}

namespace {

// The cavity, remeshed with its rim (the lips' rim) locked. Closing the lips puts the k-th upper lip-line
// vertex onto the k-th lower one, so no cavity edge may join two such partners. The rim holds the upper
// line (segments + 1 points) and then the lower one backwards.
Piece remeshCavity(const EditableMesh& opened, const std::vector<int32_t>& rim, int segments,
                   const HeadShape& shape, const MouthCavityShape& cavity) {
  std::vector<bool> locked(opened.positions.size(), false);
  std::map<int32_t, int> rimPosition;
  for (size_t k = 0; k < rim.size(); ++k) {
    locked[rim[k]] = true;
    rimPosition[rim[k]] = static_cast<int>(k);
  }
  auto xIndex = [&](int32_t v) {
    const int k = rimPosition.at(v);
    return k <= segments ? k : 2 * segments - k;
  };
  return remeshPiece(
      opened, locked, [&](Vec3d p) { return cavity.project(p); },
      // Mostly hidden: as fine as the lips at the lips, coarser deeper in.
      [&](Vec3d p) {
        return std::min(kCavityEdge, kLipEdge + 0.3 * std::max(0.0, shape.mouthCentre().z - 4 - p.z));
      },
      [&](int32_t a, int32_t b) {
        const auto ia = rimPosition.find(a), ib = rimPosition.find(b);
        if (ia == rimPosition.end() || ib == rimPosition.end()) return false;
        const bool upperA = ia->second <= segments, upperB = ib->second <= segments;
        return upperA != upperB && std::abs(xIndex(a) - xIndex(b)) <= 1 && xIndex(a) != 0 && xIndex(b) != 0 &&
               xIndex(a) != segments && xIndex(b) != segments;
      });
}

// Skin then cavity in one vertex list; the cavity's rim vertices are the skin's lip-rim vertices.
void mergeSkinAndCavity(const Piece& skin, const Piece& mouth, const std::vector<int32_t>& skinLipRim,
                        const std::vector<int32_t>& cavityRim, HeadTemplate& result,
                        std::vector<Vec3d>& positions, std::vector<Triangle>& triangles) {
  positions = skin.surface.positions;
  triangles = skin.surface.triangles;
  result.skinVertexCount = positions.size();
  result.cavityFirstVertex = positions.size();
  std::map<int32_t, int32_t> cavityRimToSkin;
  for (size_t k = 0; k < cavityRim.size(); ++k) {
    cavityRimToSkin[mouth.lockedOutput.at(cavityRim[k])] = skin.lockedOutput.at(skinLipRim[k]);
  }
  std::vector<int32_t> cavityIndex(mouth.surface.positions.size(), -1);
  for (size_t v = 0; v < mouth.surface.positions.size(); ++v) {
    const auto found = cavityRimToSkin.find(static_cast<int32_t>(v));
    if (found != cavityRimToSkin.end()) {
      cavityIndex[v] = found->second;
    } else {
      cavityIndex[v] = static_cast<int32_t>(positions.size());
      positions.push_back(mouth.surface.positions[v]);
    }
  }
  for (const Triangle& t : mouth.surface.triangles)
    triangles.push_back({cavityIndex[t[0]], cavityIndex[t[1]], cavityIndex[t[2]]});
  result.cavityVertexCount = positions.size() - result.cavityFirstVertex;
}

// The rims in the merged numbering: neck, lids medial -> lateral, lip lines right -> left.
void assignRims(const Piece& skin, const SkinRims& rims, HeadTemplate& result) {
  auto mapped = [&](const std::vector<int32_t>& rim, size_t from, size_t to) {
    std::vector<int32_t> out;
    for (size_t k = from; k < to; ++k) out.push_back(skin.lockedOutput.at(rim[k % rim.size()]));
    return out;
  };
  result.neckRim = mapped(rims.neck, 0, rims.neck.size());
  for (int eye = 0; eye < 2; ++eye) {
    const auto up = static_cast<size_t>(rims.eyeUpperSegments[eye]);
    result.upperLidRims[eye] = mapped(rims.eyes[eye], 0, up + 1);
    // The lower rim: the lateral corner, the lower points lateral -> medial, the medial corner; reversed.
    std::vector<int32_t> lower = mapped(rims.eyes[eye], up, rims.eyes[eye].size() + 1);
    std::reverse(lower.begin(), lower.end());
    result.lowerLidRims[eye] = lower;
  }
  const auto n = static_cast<size_t>(rims.lipSegments);
  result.upperLipLine = mapped(rims.lips, 0, n + 1);
  std::vector<int32_t> lowerLine = mapped(rims.lips, n, rims.lips.size() + 1);
  std::reverse(lowerLine.begin(), lowerLine.end());
  result.lowerLipLine = lowerLine;
}

void appendEyeballs(HeadTemplate& result) {
  Mesh& mesh = result.mesh;
  const RemeshedSurface eyeball = unitEyeball();
  result.eyeballVertexCount = eyeball.positions.size();
  result.eyeballRadius = HeadShape::eyeballRadius();
  result.corneaBulge = HeadShape::corneaBulge();
  for (int eye = 0; eye < 2; ++eye) {
    result.eyeCentres[eye] = HeadShape::eyeCentre(eye);
    const auto first = static_cast<int32_t>(mesh.vertexCount());
    result.eyeballFirstVertex[eye] = static_cast<size_t>(first);
    for (const Vec3d& p : eyeball.positions) appendPosition(mesh, result.eyeCentres[eye] + p);
    for (const Triangle& t : eyeball.triangles)
      mesh.triangles.push_back({t[0] + first, t[1] + first, t[2] + first});
  }
}

}  // namespace

HeadTemplate buildHeadTemplate() {
  const HeadShape shape;
  const MouthCavityShape cavity(shape);
  SkinRims rims;
  const EditableMesh openedSkin = openSkin(shape, rims);
  std::vector<Vec3d> lipRim;
  for (int32_t v : rims.lips) lipRim.push_back(openedSkin.positions[v]);
  std::vector<int32_t> cavityRim;
  const EditableMesh openedCavity = openCavity(cavity, lipRim, cavityRim);

  std::vector<bool> skinLocked(openedSkin.positions.size(), false);
  for (const auto* rim : {&rims.neck, &rims.lips, &rims.eyes[0], &rims.eyes[1]}) {
    for (int32_t v : *rim) skinLocked[v] = true;
  }
  const Piece skin = remeshPiece(
      openedSkin, skinLocked, [&](Vec3d p) { return shape.projectToSkin(p); }, headTargetEdgeLength);
  const Piece mouth = remeshCavity(openedCavity, cavityRim, rims.lipSegments, shape, cavity);

  HeadTemplate result;
  std::vector<Vec3d> positions;
  std::vector<Triangle> triangles;
  mergeSkinAndCavity(skin, mouth, rims.lips, cavityRim, result, positions, triangles);
  assignRims(skin, rims, result);
  std::vector<int> lipSide(positions.size(), 0);
  for (int32_t v : result.upperLipLine) lipSide[v] = 1;
  for (int32_t v : result.lowerLipLine) lipSide[v] = lipSide[v] == 1 ? 0 : -1;
  closeLips(shape, positions, lipSide);
  for (const Vec3d& p : positions) appendPosition(result.mesh, p);
  result.mesh.triangles = triangles;
  appendEyeballs(result);

  result.jawHinge = HeadShape::jawHinge();
  result.mouthCentre = shape.mouthCentre();
  result.cavityCentre = cavity.cavityCentre();
  findLandmarks(
      std::vector<Vec3d>(positions.begin(), positions.begin() + static_cast<long>(result.skinVertexCount)),
      result);
  return result;
}

}  // namespace n3dmm
