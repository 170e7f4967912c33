#include "model/data/face_template.h"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "model/data/smooth_falloff.h"

namespace n3dmm {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

// The face surface is star-shaped from this point (behind the face, inside the head): every point is
// kCentre + direction * radius(direction). Placing it behind the head centre keeps the rays far from
// tangent to the eyelids and the sides of the nose.
const Vec3d kCentre{0, 0, -20};

// Eyes: centres, the eyeball and the lid surface: a surface of revolution about the eye's horizontal axis,
// a sphere over the front of the eyeball that narrows less quickly towards the corners, so that the lids
// wrap around the eyeball close to it and the rays from kCentre still meet it past the corners.
const Vec3d kLeftEyeCentre{32, 12, 74};
constexpr double kEyeballRadius = 12.3;
constexpr double kCorneaBulge = 0.7;
constexpr double kCorneaAngle = 32 * kDegree;
constexpr double kLidRadius = 13.5;
constexpr double kLidSphereHalfWidth = 10.0;  // the lid surface is the sphere for |dx| up to this
constexpr double kLidSaturation = 12.9;       // past it, the sphere's profile is followed at a slowing pace
constexpr double kRimHalfWidth = 12.5;        // eye corners, along x from the eye centre
// Lid bands beyond the rims (mm) where the surface is lid, and the width over which it blends into the face.
constexpr double kUpperLidBand = 5, kUpperLidBlend = 7;
constexpr double kLowerLidBand = 2.5, kLowerLidBlend = 6;
constexpr double kCornerBand = 1, kCornerBlend = 4;

constexpr double kMouthY = -53;
constexpr double kMouthHalfWidth = 24;
const Vec3d kJawHinge{0, -5, -2};

constexpr double kLatticeSpacing = 3.35;
constexpr int kRelaxIterations = 40;

double cube(double t) {
  return t * t * t;
}

Vec3d directionOf(double theta, double phi) {
  return {std::cos(phi) * std::sin(theta), std::sin(phi), std::cos(phi) * std::cos(theta)};
}

Vec3d eyeCentre(int eye) {
  return {eye == 0 ? kLeftEyeCentre.x : -kLeftEyeCentre.x, kLeftEyeCentre.y, kLeftEyeCentre.z};
}

// Elevation angle about an eye's horizontal axis (0 straight ahead, positive up) of a lid rim at t in
// [0, 1] from the medial corner to the lateral one. The canthal line tilts up laterally; the upper lid
// peaks slightly medially, the lower one slightly laterally.
double rimAngle(bool upper, double t) {
  const double centreAngle = (-2 + 5 * t) * kDegree;
  const double openness = std::sin(kPi * clamp01(t));
  return upper ? centreAngle + 22 * kDegree * std::pow(openness, 0.75) * (1 - 0.12 * (t - 0.45))
               : centreAngle - 19 * kDegree * std::pow(openness, 0.9) * (1 + 0.12 * (t - 0.55));
}

// Distance of the lid surface from an eye's horizontal axis at offset dx along it.
double lidAxisDistance(double dx) {
  const double a = std::abs(dx), knee = kLidSphereHalfWidth, span = kLidSaturation - kLidSphereHalfWidth;
  const double s = a <= knee ? a : knee + span * std::tanh((a - knee) / span);
  return std::sqrt(kLidRadius * kLidRadius - s * s);
}

Vec3d rimPoint(int eye, bool upper, double t) {
  const double dx = (eye == 0 ? 1 : -1) * kRimHalfWidth * (2 * t - 1);
  const double angle = rimAngle(upper, t), rho = lidAxisDistance(dx);
  return eyeCentre(eye) + Vec3d{dx, rho * std::sin(angle), rho * std::cos(angle)};
}

// How much of the surface at lid point p of an eye is lid: 1 over the lids (a band above and below the
// opening), falling smoothly to 0 where the face takes over (lid crease, cheek, the corners' skin).
double lidZoneWeight(int eye, Vec3d p) {
  const Vec3d q = p - eyeCentre(eye);
  const double lateral = (eye == 0 ? 1 : -1) * q.x;
  const double t = (lateral + kRimHalfWidth) / (2 * kRimHalfWidth);
  const double beyondCorner = std::max(std::abs(lateral) - kRimHalfWidth, 0.0);
  const double rho = std::hypot(q.y, q.z), angle = std::atan2(q.y, q.z);
  const double above = (angle - rimAngle(true, t)) * rho, below = (rimAngle(false, t) - angle) * rho;
  return (1 - smoothstep(kUpperLidBand, kUpperLidBand + kUpperLidBlend, above)) *
         (1 - smoothstep(kLowerLidBand, kLowerLidBand + kLowerLidBlend, below)) *
         (1 - smoothstep(kCornerBand, kCornerBand + kCornerBlend, beyondCorner));
}

// The shape of the face surface as a radius along each direction from kCentre.
class FaceShape {
 public:
  // A rounded head: superellipse across x-z, blended with y by a second exponent; the lower face is
  // narrower and its front flatter (the jaw), the upper head rounder.
  double baseRadius(Vec3d d) const {
    const double below = smoothstep(0.0, -0.75, d.y);
    const double a = 78 - 16 * below;
    const double c = 108;
    const double p = 2.8;
    const double q = d.y >= 0 ? 2.8 : 2.8 + 0.6 * below;
    const double b = d.y >= 0 ? 112 : 122;
    const double xz = std::pow(std::pow(std::abs(d.x) / a, p) + std::pow(std::abs(d.z) / c, p), q / p);
    return std::pow(xz + std::pow(std::abs(d.y) / b, q), -1 / q);
  }

  double radius(Vec3d d) const {
    const double rBase = baseRadius(d);
    const Vec3d base = kCentre + d * rBase;
    double r = rBase + featureDisplacement(base.x, base.y);
    for (int eye = 0; eye < 2; ++eye) {
      // Wherever the skin would dip into the eyeball, it rides over it instead; over the lids it is lid.
      double rClear = 0, rLid = 0;
      if (sphereRadius(eye, d, kLidRadius, rClear)) r = smoothMax(r, rClear, 2.0);
      if (lidRadius(eye, d, rLid)) r += lidZoneWeight(eye, kCentre + d * rLid) * (rLid - r);
    }
    return r;
  }

  Vec3d point(Vec3d d) const { return kCentre + d * radius(d); }

 private:
  // Radial displacement of the facial features at the base point (x, y), in millimetres.
  static double featureDisplacement(double x, double y) {
    const double ax = std::abs(x);
    double d = 0;
    // Brow ridge arching down laterally, glabella, nasion.
    const double browY = 31 - 0.004 * x * x;
    d += 4 * bump(0, y - browY, 1, 9) * bump(x, 0, 58, 1) * (0.55 + 0.45 * smoothstep(4, 24, ax));
    d += 2.5 * bump(x, y - 28, 14, 10);
    d += -2.5 * bump(x, y - 19, 10, 6);
    // Shallow eye sockets (the lids and the skin riding over the eyeballs shape the rest), temples.
    d += -3.5 * plateau(ax - 31, y - 11, 22, 16, 0.3);
    d += -2.5 * bump(ax - 64, y - 30, 18, 24);
    // Nose: dorsum from the nasion to the tip, tip bulb, alar wings, nostrils, alar creases.
    if (y < 30 && y > -34) {
      const double t = clamp01((24 - y) / 46);
      const double height = (3 + 13 * std::pow(t, 1.3)) * smoothstep(32, 22, y) * smoothstep(-34, -18, y);
      const double halfWidth = 6.5 + 4 * t;
      d += height * bump(x, 0, halfWidth * 1.6, 1);
    }
    d += 8 * bump(x, y + 21, 10, 10);
    d += 8 * bump(ax - 13, y + 25, 8, 7);
    d += -1.5 * bump(ax - 19.5, y + 24, 3, 6);
    d += -2.5 * bump(ax - 6, y + 31, 4, 2.5);
    // Cheekbones, the lateral orbital rims, cheeks.
    d += 5 * bump(ax - 45, y + 4, 28, 22);
    d += 2 * bump(ax - 49, y - 12, 12, 14);
    d += 2.5 * bump(ax - 34, y + 38, 28, 26);
    // Mouth: the dental arch, upper lip, philtrum, lower lip, the groove below it.
    d += 8 * bump(x, y + 50, 36, 28);
    d += 4 * bump(x, y - kMouthY - 2.5, 22, 5.5);
    d += -1 * bump(x, y + 40, 3.5, 9);
    d += 4.5 * bump(x, y - kMouthY + 3.5, 20, 6.5);
    d += -2 * bump(x, y + 67, 18, 5);
    // Chin and jaw angles.
    d += 9 * bump(x, y + 84, 22, 17);
    d += 2 * bump(ax - 56, y + 70, 18, 18);
    return d;
  }

  // Where the ray along d leaves an eye's lid surface, if it meets it: bisection from the ray's closest
  // approach to the eye's axis, which is inside the surface when the ray meets it.
  static bool lidRadius(int eye, Vec3d d, double& rLid) {
    const Vec3d o = kCentre - eyeCentre(eye);
    if (length(o - d * dot(o, d)) > 2 * kLidRadius) return false;
    auto outside = [&](double t) {
      const Vec3d p = o + d * t;
      return std::hypot(p.y, p.z) > lidAxisDistance(p.x);
    };
    double low = -(o.y * d.y + o.z * d.z) / (d.y * d.y + d.z * d.z);
    if (outside(low)) return false;
    double high = low + 4 * kLidRadius;
    for (int i = 0; i < 40; ++i) {
      const double mid = 0.5 * (low + high);
      (outside(mid) ? high : low) = mid;
    }
    rLid = 0.5 * (low + high);
    return true;
  }

  // Where the ray along d leaves the sphere of the given radius about an eye's centre, if it meets it.
  static bool sphereRadius(int eye, Vec3d d, double radius, double& r) {
    const Vec3d s0 = kCentre - eyeCentre(eye);
    const double b = dot(s0, d), c = dot(s0, s0) - radius * radius;
    const double discriminant = b * b - c;
    if (discriminant <= 0) return false;
    r = -b + std::sqrt(discriminant);
    return true;
  }

  static double smoothMax(double a, double b, double k) {
    const double h = std::max(k - std::abs(a - b), 0.0) / k;
    return std::max(a, b) + h * h * k / 4;
  }
};

// Arc-length coordinates (u, v) over the base head, used to lay out a lattice of even spacing: v is the
// arc length along the midline from elevation 0, u the arc length along each row of constant elevation.
class ArcLengthMap {
 public:
  explicit ArcLengthMap(const FaceShape& shape) {
    v_.resize(kPhiSamples);
    u_.assign(kPhiSamples * kThetaSamples, 0.0);
    auto basePoint = [&](double theta, double phi) {
      const Vec3d d = directionOf(theta, phi);
      return kCentre + d * shape.baseRadius(d);
    };
    for (int i = 0; i < kPhiSamples; ++i) {
      const double phi = phiAt(i);
      for (int j = 1; j < kThetaSamples; ++j) {
        u_[i * kThetaSamples + j] = u_[i * kThetaSamples + j - 1] +
                                    length(basePoint(thetaAt(j), phi) - basePoint(thetaAt(j - 1), phi));
      }
    }
    const int zero = static_cast<int>(std::lround(-kPhiLow / phiStep()));
    v_[zero] = 0;
    for (int i = zero + 1; i < kPhiSamples; ++i) {
      v_[i] = v_[i - 1] + length(basePoint(0, phiAt(i)) - basePoint(0, phiAt(i - 1)));
    }
    for (int i = zero - 1; i >= 0; --i) {
      v_[i] = v_[i + 1] - length(basePoint(0, phiAt(i)) - basePoint(0, phiAt(i + 1)));
    }
  }

  // (theta, phi) -> (u, v)
  std::pair<double, double> forward(double theta, double phi) const {
    const double fi = std::min(std::max((phi - kPhiLow) / phiStep(), 0.0), kPhiSamples - 1.001);
    const int i = static_cast<int>(fi);
    const double fj = std::min(std::abs(theta) / thetaStep(), kThetaSamples - 1.001);
    const int j = static_cast<int>(fj);
    const double a = fi - i, b = fj - j;
    auto u = [&](int ii, int jj) { return u_[ii * kThetaSamples + jj]; };
    const double uu =
        (1 - a) * ((1 - b) * u(i, j) + b * u(i, j + 1)) + a * ((1 - b) * u(i + 1, j) + b * u(i + 1, j + 1));
    return {theta < 0 ? -uu : uu, (1 - a) * v_[i] + a * v_[i + 1]};
  }

  // (u, v) -> (theta, phi) by inverting the monotone tables.
  std::pair<double, double> inverse(double u, double v) const {
    int i = static_cast<int>(std::upper_bound(v_.begin(), v_.end(), v) - v_.begin()) - 1;
    i = std::min(std::max(i, 0), kPhiSamples - 2);
    const double a = clamp01((v - v_[i]) / (v_[i + 1] - v_[i]));
    const double phi = phiAt(i) + a * phiStep();
    auto rowU = [&](int j) {
      return (1 - a) * u_[i * kThetaSamples + j] + a * u_[(i + 1) * kThetaSamples + j];
    };
    const double target = std::abs(u);
    int low = 0, high = kThetaSamples - 1;
    while (high - low > 1) {
      const int mid = (low + high) / 2;
      (rowU(mid) <= target ? low : high) = mid;
    }
    const double b = clamp01((target - rowU(low)) / (rowU(high) - rowU(low)));
    const double theta = thetaAt(low) + b * thetaStep();
    return {u < 0 ? -theta : theta, phi};
  }

 private:
  static constexpr int kPhiSamples = 470;
  static constexpr int kThetaSamples = 341;
  static constexpr double kPhiLow = -70 * kDegree;
  static constexpr double kPhiHigh = 47 * kDegree;
  static constexpr double kThetaHigh = 85 * kDegree;
  static double phiStep() { return (kPhiHigh - kPhiLow) / (kPhiSamples - 1); }
  static double thetaStep() { return kThetaHigh / (kThetaSamples - 1); }
  static double phiAt(int i) { return kPhiLow + i * phiStep(); }
  static double thetaAt(int j) { return j * thetaStep(); }

  std::vector<double> v_;
  std::vector<double> u_;
};

std::pair<double, double> anglesOf(Vec3d p) {
  const Vec3d d = normalized(p - kCentre);
  return {std::atan2(d.x, d.z), std::asin(std::max(-1.0, std::min(1.0, d.y)))};
}

// Where the face mask ends: a rounded rectangle in (theta, phi).
bool insideOutline(double theta, double phi) {
  const double thetaMax = 72 * kDegree;
  const double phiLow = -52 * kDegree, phiHigh = 44 * kDegree;
  const double tx = std::abs(theta) / thetaMax;
  const double ty = std::abs(phi - 0.5 * (phiLow + phiHigh)) / (0.5 * (phiHigh - phiLow));
  return std::pow(tx, 4) + std::pow(ty, 4) <= 1;
}

// An eye opening's rims as curves v(u) in lattice coordinates, sampled medial to lateral.
struct EyeOpening {
  std::vector<std::pair<double, double>> upper, lower;  // (u, v) samples
  double uLow = 0, uHigh = 0;
};

EyeOpening eyeOpening(int eye, const ArcLengthMap& map) {
  EyeOpening opening;
  constexpr int kSamples = 61;
  for (int k = 0; k < kSamples; ++k) {
    const double t = static_cast<double>(k) / (kSamples - 1);
    for (int upper = 0; upper < 2; ++upper) {
      const auto [theta, phi] = anglesOf(rimPoint(eye, upper == 1, t));
      (upper ? opening.upper : opening.lower).push_back(map.forward(theta, phi));
    }
  }
  opening.uLow = std::min(opening.upper.front().first, opening.upper.back().first);
  opening.uHigh = std::max(opening.upper.front().first, opening.upper.back().first);
  return opening;
}

// v of a rim curve at u (clamped to the curve's ends).
double rimV(const std::vector<std::pair<double, double>>& curve, double u) {
  for (size_t k = 1; k < curve.size(); ++k) {
    const double u0 = curve[k - 1].first, u1 = curve[k].first;
    if ((u - u0) * (u - u1) <= 0 && u0 != u1) {
      const double a = (u - u0) / (u1 - u0);
      return curve[k - 1].second + a * (curve[k].second - curve[k - 1].second);
    }
  }
  const bool nearFront = std::abs(u - curve.front().first) < std::abs(u - curve.back().first);
  return nearFront ? curve.front().second : curve.back().second;
}

bool nearOpening(const EyeOpening& opening, double u, double v, double margin) {
  if (u < opening.uLow - margin || u > opening.uHigh + margin) return false;
  return v > rimV(opening.lower, u) - margin && v < rimV(opening.upper, u) + margin;
}

// A point at arc-length fraction f along a polyline.
std::pair<double, double> alongPolyline(const std::vector<std::pair<double, double>>& curve, double f) {
  std::vector<double> cumulative(curve.size(), 0.0);
  for (size_t k = 1; k < curve.size(); ++k) {
    cumulative[k] = cumulative[k - 1] +
                    std::hypot(curve[k].first - curve[k - 1].first, curve[k].second - curve[k - 1].second);
  }
  const double target = f * cumulative.back();
  size_t k = 1;
  while (k + 1 < curve.size() && cumulative[k] < target) ++k;
  const double a = clamp01((target - cumulative[k - 1]) / (cumulative[k] - cumulative[k - 1]));
  return {curve[k - 1].first + a * (curve[k].first - curve[k - 1].first),
          curve[k - 1].second + a * (curve[k].second - curve[k - 1].second)};
}

// The triangular lattice in (u, v) with the mouth row at row 0: row j has v = vMouth + j * rowSpacing and
// columns k (of the parity of j) at u = k * spacing / 2.
struct Lattice {
  std::vector<double> u, v;  // per vertex, lattice coordinates
  std::vector<Triangle> triangles;
  std::vector<int32_t> upperLipLine, lowerLipLine;
};

Lattice buildLattice(const ArcLengthMap& map, double vMouth, const std::array<EyeOpening, 2>& eyes) {
  const double h = kLatticeSpacing;
  const double rowSpacing = h * std::sqrt(3.0) / 2;
  const int rowLow = -40, rowHigh = 60, columnLimit = 140;
  const int columns = 2 * columnLimit + 1;
  std::vector<int32_t> index(static_cast<size_t>((rowHigh - rowLow + 1) * columns), -1);
  auto slot = [&](int j, int k) -> int32_t& { return index[(j - rowLow) * columns + (k + columnLimit)]; };
  auto exists = [&](int j, int k) {
    return j >= rowLow && j <= rowHigh && k >= -columnLimit && k <= columnLimit && slot(j, k) >= 0;
  };
  Lattice lattice;
  for (int j = rowLow; j <= rowHigh; ++j) {
    for (int k = -columnLimit; k <= columnLimit; ++k) {
      if ((j - k) % 2 != 0) continue;
      const double u = k * h / 2, v = vMouth + j * rowSpacing;
      const auto [theta, phi] = map.inverse(u, v);
      if (!insideOutline(theta, phi)) continue;
      if (nearOpening(eyes[0], u, v, 0.15 * h) || nearOpening(eyes[1], u, v, 0.15 * h)) continue;
      slot(j, k) = static_cast<int32_t>(lattice.u.size());
      lattice.u.push_back(u);
      lattice.v.push_back(v);
    }
  }
  if (exists(0, -1) || !exists(0, 0)) throw std::logic_error("buildLattice: the mouth row lost its centre");
  // The slit: vertices of row 0 strictly between the corners get a copy for the lower lip's triangles.
  const int cornerColumn = 2 * static_cast<int>(std::lround(kMouthHalfWidth / h));
  std::map<int, int32_t> lowerCopy;
  for (int k = -cornerColumn; k <= cornerColumn; k += 2) {
    if (!exists(0, k)) throw std::logic_error("buildLattice: the mouth slit leaves the face");
    if (std::abs(k) < cornerColumn) {
      lowerCopy[k] = static_cast<int32_t>(lattice.u.size());
      lattice.u.push_back(lattice.u[slot(0, k)]);
      lattice.v.push_back(lattice.v[slot(0, k)]);
    }
    lattice.upperLipLine.push_back(slot(0, k));
    lattice.lowerLipLine.push_back(std::abs(k) < cornerColumn ? lowerCopy[k] : slot(0, k));
  }
  // Triangles of the strip between rows j and j + 1, counter-clockwise in (u, v), which faces outward.
  for (int j = rowLow; j < rowHigh; ++j) {
    auto vertex = [&](int jj, int kk) {
      if (j == -1 && jj == 0 && lowerCopy.count(kk)) return lowerCopy[kk];
      return slot(jj, kk);
    };
    for (int k = -columnLimit; k + 3 <= columnLimit; ++k) {
      if ((j - k) % 2 != 0) continue;
      if (exists(j, k) && exists(j, k + 2) && exists(j + 1, k + 1)) {
        lattice.triangles.push_back({vertex(j, k), vertex(j, k + 2), vertex(j + 1, k + 1)});
      }
      if (exists(j + 1, k + 1) && exists(j, k + 2) && exists(j + 1, k + 3)) {
        lattice.triangles.push_back({vertex(j + 1, k + 1), vertex(j, k + 2), vertex(j + 1, k + 3)});
      }
    }
  }
  return lattice;
}

// Removes triangles hanging on by one vertex at the boundary (a vertex used by a single triangle), then
// unused vertices, renumbering the lattice.
void removeEars(Lattice& lattice) {
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<int> uses(lattice.u.size(), 0);
    for (const Triangle& t : lattice.triangles) {
      for (int32_t v : t) ++uses[v];
    }
    std::vector<Triangle> kept;
    for (const Triangle& t : lattice.triangles) {
      const bool ear = uses[t[0]] == 1 || uses[t[1]] == 1 || uses[t[2]] == 1;
      if (ear) {
        changed = true;
      } else {
        kept.push_back(t);
      }
    }
    lattice.triangles.swap(kept);
  }
  std::vector<int32_t> newIndex(lattice.u.size(), -1);
  std::vector<double> u, v;
  for (const Triangle& t : lattice.triangles) {
    for (int32_t vertex : t) {
      if (newIndex[vertex] < 0) newIndex[vertex] = 0;
    }
  }
  for (size_t i = 0; i < lattice.u.size(); ++i) {
    if (newIndex[i] < 0) continue;
    newIndex[i] = static_cast<int32_t>(u.size());
    u.push_back(lattice.u[i]);
    v.push_back(lattice.v[i]);
  }
  for (Triangle& t : lattice.triangles) {
    for (int32_t& vertex : t) vertex = newIndex[vertex];
  }
  for (auto* line : {&lattice.upperLipLine, &lattice.lowerLipLine}) {
    for (int32_t& vertex : *line) {
      vertex = newIndex[vertex];
      if (vertex < 0) throw std::logic_error("removeEars: a lip vertex was removed");
    }
  }
  lattice.u.swap(u);
  lattice.v.swap(v);
}

// Boundary loops, each in the order of its directed boundary edges (face on the left).
std::vector<std::vector<int32_t>> boundaryLoops(size_t vertexCount, const std::vector<Triangle>& triangles) {
  std::map<std::pair<int32_t, int32_t>, int> directed;
  for (const Triangle& t : triangles) {
    for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
  }
  std::vector<int32_t> next(vertexCount, -1);
  for (const auto& [edge, count] : directed) {
    if (count != 1) throw std::logic_error("boundaryLoops: a directed edge is used twice");
    if (directed.count({edge.second, edge.first})) continue;
    if (next[edge.first] >= 0) throw std::logic_error("boundaryLoops: a boundary vertex is pinched");
    next[edge.first] = edge.second;
  }
  std::vector<std::vector<int32_t>> loops;
  std::vector<bool> seen(vertexCount, false);
  for (size_t start = 0; start < vertexCount; ++start) {
    if (next[start] < 0 || seen[start]) continue;
    std::vector<int32_t> loop;
    for (int32_t v = static_cast<int32_t>(start); !seen[v]; v = next[v]) {
      seen[v] = true;
      loop.push_back(v);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

// Moves an eye hole's boundary loop onto the rim curves: the loop vertices nearest the two corners become
// the corners, and the two chains between them are spread evenly along the upper and lower rims.
void snapEyeLoop(const std::vector<int32_t>& loop, const EyeOpening& opening, Lattice& lattice,
                 std::vector<int32_t>& upperRim, std::vector<int32_t>& lowerRim) {
  const auto medial = opening.upper.front(), lateral = opening.upper.back();
  auto nearest = [&](std::pair<double, double> target) {
    size_t best = 0;
    double bestDistance = 1e30;
    for (size_t i = 0; i < loop.size(); ++i) {
      const double distance =
          std::hypot(lattice.u[loop[i]] - target.first, lattice.v[loop[i]] - target.second);
      if (distance < bestDistance) bestDistance = distance, best = i;
    }
    return best;
  };
  const size_t iMedial = nearest(medial), iLateral = nearest(lateral);
  auto chain = [&](size_t from, size_t to) {
    std::vector<int32_t> vertices;
    for (size_t i = from;; i = (i + 1) % loop.size()) {
      vertices.push_back(loop[i]);
      if (i == to) break;
    }
    return vertices;
  };
  std::vector<int32_t> first = chain(iMedial, iLateral), second = chain(iLateral, iMedial);
  std::reverse(second.begin(), second.end());  // medial to lateral as well
  auto meanV = [&](const std::vector<int32_t>& vertices) {
    double sum = 0;
    for (int32_t v : vertices) sum += lattice.v[v];
    return sum / vertices.size();
  };
  if (meanV(first) < meanV(second)) std::swap(first, second);
  upperRim = first;
  lowerRim = second;
  for (int upper = 0; upper < 2; ++upper) {
    const std::vector<int32_t>& rim = upper ? upperRim : lowerRim;
    const auto& curve = upper ? opening.upper : opening.lower;
    for (size_t i = 0; i < rim.size(); ++i) {
      const auto [u, v] = alongPolyline(curve, static_cast<double>(i) / (rim.size() - 1));
      lattice.u[rim[i]] = u;
      lattice.v[rim[i]] = v;
    }
  }
}

// Smooths the lattice's staircase along the outer boundary (in lattice coordinates).
void smoothLoop(const std::vector<int32_t>& loop, Lattice& lattice) {
  const size_t n = loop.size();
  for (int iteration = 0; iteration < 10; ++iteration) {
    std::vector<double> u(n), v(n);
    for (size_t i = 0; i < n; ++i) {
      const int32_t a = loop[(i + n - 1) % n], b = loop[i], c = loop[(i + 1) % n];
      u[i] = 0.5 * lattice.u[b] + 0.25 * (lattice.u[a] + lattice.u[c]);
      v[i] = 0.5 * lattice.v[b] + 0.25 * (lattice.v[a] + lattice.v[c]);
    }
    for (size_t i = 0; i < n; ++i) lattice.u[loop[i]] = u[i], lattice.v[loop[i]] = v[i];
  }
}

// Vertex neighbours over the triangles, sorted.
std::vector<std::vector<int32_t>> neighbours(size_t vertexCount, const std::vector<Triangle>& triangles) {
  std::vector<std::vector<int32_t>> ring(vertexCount);
  for (const Triangle& t : triangles) {
    for (int e = 0; e < 3; ++e) {
      ring[t[e]].push_back(t[(e + 1) % 3]);
      ring[t[e]].push_back(t[(e + 2) % 3]);
    }
  }
  for (auto& r : ring) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  return ring;
}

// An icosphere of the given subdivision level (level 2: 162 vertices) on the unit sphere, with one vertex
// on +z where the cornea's apex goes.
void unitIcosphere(int level, std::vector<Vec3d>& vertices, std::vector<Triangle>& triangles) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  vertices = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
              {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  triangles = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
               {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
               {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (Vec3d& v : vertices) v = normalized(v);
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int32_t, int32_t>, int32_t> midpoints;
    auto midpoint = [&](int32_t a, int32_t b) {
      const auto key = std::minmax(a, b);
      auto found = midpoints.find(key);
      if (found != midpoints.end()) return found->second;
      vertices.push_back(normalized(vertices[a] + vertices[b]));
      const int32_t index = static_cast<int32_t>(vertices.size() - 1);
      midpoints[key] = index;
      return index;
    };
    std::vector<Triangle> finer;
    for (const Triangle& t : triangles) {
      const int32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      finer.push_back({t[0], ab, ca});
      finer.push_back({t[1], bc, ab});
      finer.push_back({t[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    triangles.swap(finer);
  }
  // Rotate about x so that vertex 5, (0, 1, g), lands on +z.
  const double angle = std::atan2(1.0, g);
  const double c = std::cos(angle), s = std::sin(angle);
  for (Vec3d& v : vertices) v = {v.x, c * v.y - s * v.z, s * v.y + c * v.z};
}

void appendPosition(Mesh& mesh, Vec3d p) {
  mesh.positions.push_back(static_cast<float>(p.x));
  mesh.positions.push_back(static_cast<float>(p.y));
  mesh.positions.push_back(static_cast<float>(p.z));
}

// The base point's elevation at which the midline reaches height y.
double elevationOfMidlineHeight(const FaceShape& shape, double y) {
  double low = -80 * kDegree, high = 40 * kDegree;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (low + high);
    const Vec3d d = directionOf(0, mid);
    ((kCentre + d * shape.baseRadius(d)).y < y ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

}  // namespace

FaceTemplate buildFaceTemplate() {
  const FaceShape shape;
  const ArcLengthMap map(shape);
  const double vMouth = map.forward(0, elevationOfMidlineHeight(shape, kMouthY)).second;
  const std::array<EyeOpening, 2> openings = {eyeOpening(0, map), eyeOpening(1, map)};

  Lattice lattice = buildLattice(map, vMouth, openings);
  removeEars(lattice);
  const size_t faceCount = lattice.u.size();

  // Classify the boundary loops: the outer one, the two eye holes, the mouth slit.
  FaceTemplate result;
  std::vector<bool> fixed(faceCount, false);
  for (const std::vector<int32_t>& loop : boundaryLoops(faceCount, lattice.triangles)) {
    for (int32_t v : loop) fixed[v] = true;
    double u = 0, v = 0;
    for (int32_t vertex : loop) u += lattice.u[vertex], v += lattice.v[vertex];
    u /= loop.size();
    v /= loop.size();
    bool eyeLoop = false;
    for (int eye = 0; eye < 2; ++eye) {
      if (!nearOpening(openings[eye], u, v, 0)) continue;
      snapEyeLoop(loop, openings[eye], lattice, result.upperLidRims[eye], result.lowerLidRims[eye]);
      eyeLoop = true;
    }
    const bool mouthLoop = std::find(loop.begin(), loop.end(), lattice.upperLipLine[1]) != loop.end();
    if (!eyeLoop && !mouthLoop) smoothLoop(loop, lattice);
  }
  for (int eye = 0; eye < 2; ++eye) {
    if (result.upperLidRims[eye].size() < 4 || result.lowerLidRims[eye].size() < 4) {
      throw std::logic_error("buildFaceTemplate: eye opening " + std::to_string(eye) + " was not cut");
    }
  }

  // Surface positions; the slit's two lines part by a small gap that closes at the corners, and roll in.
  std::vector<Vec3d> positions(faceCount);
  for (size_t i = 0; i < faceCount; ++i) {
    const auto [theta, phi] = map.inverse(lattice.u[i], lattice.v[i]);
    positions[i] = shape.point(directionOf(theta, phi));
  }
  for (int upper = 0; upper < 2; ++upper) {
    const std::vector<int32_t>& line = upper ? lattice.upperLipLine : lattice.lowerLipLine;
    const double halfWidth = lattice.u[line.back()];
    for (size_t i = 1; i + 1 < line.size(); ++i) {
      const double a = lattice.u[line[i]] / halfWidth;
      const double open = 1 - a * a * a * a;
      const Vec3d inward = normalized(kCentre - positions[line[i]]);
      positions[line[i]] =
          positions[line[i]] + Vec3d{0, (upper ? 0.5 : -0.5) * open, 0} + inward * (0.8 * open);
    }
  }

  // Relax the interior towards even, well-shaped triangles, keeping every vertex on the surface.
  const std::vector<std::vector<int32_t>> ring = neighbours(faceCount, lattice.triangles);
  std::vector<Vec3d> relaxed = positions;
  for (int iteration = 0; iteration < kRelaxIterations; ++iteration) {
    for (size_t i = 0; i < faceCount; ++i) {
      if (fixed[i]) continue;
      Vec3d centroid;
      for (int32_t n : ring[i]) centroid = centroid + positions[n];
      relaxed[i] = shape.point(normalized(centroid * (1.0 / ring[i].size()) - kCentre));
    }
    positions.swap(relaxed);
    relaxed = positions;
  }

  Mesh& mesh = result.mesh;
  for (const Vec3d& p : positions) appendPosition(mesh, p);
  mesh.triangles = lattice.triangles;
  result.faceVertexCount = faceCount;
  result.upperLipLine = lattice.upperLipLine;
  result.lowerLipLine = lattice.lowerLipLine;

  // Eyeballs with a corneal bulge looking along +z.
  std::vector<Vec3d> sphere;
  std::vector<Triangle> sphereTriangles;
  unitIcosphere(2, sphere, sphereTriangles);
  result.eyeballVertexCount = sphere.size();
  result.eyeballRadius = kEyeballRadius;
  result.corneaBulge = kCorneaBulge;
  for (int eye = 0; eye < 2; ++eye) {
    result.eyeCentres[eye] = eyeCentre(eye);
    const int32_t first = static_cast<int32_t>(mesh.vertexCount());
    result.eyeballFirstVertex[eye] = static_cast<size_t>(first);
    for (const Vec3d& n : sphere) {
      const double angle = std::acos(std::max(-1.0, std::min(1.0, n.z)));
      const double bulge =
          angle < kCorneaAngle ? kCorneaBulge * cube(1 - (angle / kCorneaAngle) * (angle / kCorneaAngle)) : 0;
      appendPosition(mesh, result.eyeCentres[eye] + n * (kEyeballRadius + bulge));
    }
    for (const Triangle& t : sphereTriangles)
      mesh.triangles.push_back({t[0] + first, t[1] + first, t[2] + first});
  }

  // Landmarks.
  result.surfaceCentre = kCentre;
  result.jawHinge = kJawHinge;
  const size_t middle = result.upperLipLine.size() / 2;
  result.mouthCentre =
      (positions[result.upperLipLine[middle]] + positions[result.lowerLipLine[middle]]) * 0.5;
  double bestChin = -1e30, bestForehead = 1e30, bestNose = -1e30;
  for (size_t i = 0; i < faceCount; ++i) {
    const Vec3d& p = positions[i];
    if (p.z > bestNose) bestNose = p.z, result.noseTipVertex = static_cast<int32_t>(i);
    if (std::abs(p.x) > 0.01) continue;
    if (p.y < -70 && p.z > bestChin) bestChin = p.z, result.chinVertex = static_cast<int32_t>(i);
    if (std::abs(p.y - 60) < bestForehead)
      bestForehead = std::abs(p.y - 60), result.foreheadVertex = static_cast<int32_t>(i);
  }
  return result;
}

}  // namespace n3dmm
