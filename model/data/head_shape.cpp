#include "model/data/head_shape.h"

#include <algorithm>
#include <cmath>

#include "model/data/smooth_falloff.h"

namespace n3dmm {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

// Behind the head's centre, so that the rays meet the lids and the sides of the nose well away from
// tangent, and reach the lid surface past the eyes' corners.
const Vec3d kCentre{0, 0, -20};

// Eyes (as the earlier face mask had them): the eyeball, and the lid surface: a surface of revolution about
// the eye's horizontal axis, a sphere over the front of the eyeball that narrows less quickly towards the
// corners, so that the lids wrap the eyeball closely and rotating a lid about the axis keeps it outside.
const Vec3d kLeftEyeCentre{32, 12, 74};
constexpr double kEyeballRadius = 12.3;
constexpr double kCorneaBulge = 0.7;
constexpr double kCorneaAngle = 32 * kDegree;
constexpr double kLidRadius = 13.5;
constexpr double kLidSphereHalfWidth = 10.0;
constexpr double kLidSaturation = 12.9;
constexpr double kRimHalfWidth = 12.5;
constexpr double kUpperLidBand = 5, kUpperLidBlend = 7;
constexpr double kLowerLidBand = 2.5, kLowerLidBlend = 6;
constexpr double kCornerBand = 1, kCornerBlend = 4;

constexpr double kMouthHalfWidth = 24;
constexpr double kMouthY = -53;
constexpr double kLipGap = 1.2;
const Vec3d kJawHinge{0, -5, -2};

// Neck: an elliptic cylinder about a vertical axis behind the centre, joined to the head smoothly.
constexpr double kNeckHalfWidth = 54, kNeckHalfDepth = 55, kNeckAxisZ = -30;
constexpr double kNeckBottomY = -150;

double smoothMax(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::max(a, b) + h * h * k / 4;
}

// Elevation of a lid rim at t in [0, 1] from the medial corner to the lateral one, about the eye's
// horizontal axis (0 straight ahead, positive up). The canthal line tilts up laterally.
double rimAngle(bool upper, double t) {
  const double centreAngle = (-2 + 5 * t) * kDegree;
  const double openness = std::sin(kPi * clamp01(t));
  return upper ? centreAngle + 22 * kDegree * std::pow(openness, 0.75) * (1 - 0.12 * (t - 0.45))
               : centreAngle - 19 * kDegree * std::pow(openness, 0.9) * (1 + 0.12 * (t - 0.55));
}

double lidAxisDistance(double dx) {
  const double a = std::abs(dx), knee = kLidSphereHalfWidth, span = kLidSaturation - kLidSphereHalfWidth;
  const double s = a <= knee ? a : knee + span * std::tanh((a - knee) / span);
  return std::sqrt(kLidRadius * kLidRadius - s * s);
}

// How much of the skin at lid point p is lid: 1 over a band above and below the opening, 0 where the
// face takes over (lid crease, cheek, the corners' skin).
double lidZoneWeight(int eye, Vec3d p) {
  const Vec3d q = p - HeadShape::eyeCentre(eye);
  const double lateral = (eye == 0 ? 1 : -1) * q.x;
  const double t = (lateral + kRimHalfWidth) / (2 * kRimHalfWidth);
  const double beyondCorner = std::max(std::abs(lateral) - kRimHalfWidth, 0.0);
  const double rho = std::hypot(q.y, q.z), angle = std::atan2(q.y, q.z);
  const double above = (angle - rimAngle(true, t)) * rho, below = (rimAngle(false, t) - angle) * rho;
  return (1 - smoothstep(kUpperLidBand, kUpperLidBand + kUpperLidBlend, above)) *
         (1 - smoothstep(kLowerLidBand, kLowerLidBand + kLowerLidBlend, below)) *
         (1 - smoothstep(kCornerBand, kCornerBand + kCornerBlend, beyondCorner));
}

// Where the ray along d leaves an eye's lid surface, if it meets it, and how clearly it does (0 for a ray
// that only grazes it, rising to 1 for one that passes well inside): bisection from the ray's closest
// approach to the eye's axis, which is inside the surface when the ray meets it.
bool lidRadius(int eye, Vec3d d, double& rLid, double& clearance) {
  const Vec3d o = kCentre - HeadShape::eyeCentre(eye);
  if (length(o - d * dot(o, d)) > 3 * kLidRadius) return false;
  auto inside = [&](double t) {
    const Vec3d p = o + d * t;
    return lidAxisDistance(p.x) - std::hypot(p.y, p.z);
  };
  double low = -(o.y * d.y + o.z * d.z) / (d.y * d.y + d.z * d.z);
  const double depth = inside(low);
  if (depth <= 0) return false;
  clearance = smoothstep(0, 4, depth);
  double high = low + 4 * kLidRadius;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (low + high);
    (inside(mid) < 0 ? high : low) = mid;
  }
  rLid = 0.5 * (low + high);
  return true;
}

// Where the ray along d leaves the sphere of the given radius about an eye's centre, if it meets it, and
// how clearly (0 at the sphere's outline seen from the centre, 1 well inside it).
bool sphereRadius(int eye, Vec3d d, double radius, double& r, double& clearance) {
  const Vec3d s0 = kCentre - HeadShape::eyeCentre(eye);
  const double b = dot(s0, d), c = dot(s0, s0) - radius * radius;
  const double discriminant = b * b - c;
  if (discriminant <= 0) return false;
  r = -b + std::sqrt(discriminant);
  clearance = smoothstep(0, 4, std::sqrt(discriminant));
  return true;
}

// Radial relief of the face at base point (x, y), millimetres (brows, nose, cheeks, lips, chin).
double faceRelief(double x, double y) {
  const double ax = std::abs(x);
  double d = 0;
  const double browY = 31 - 0.004 * x * x;
  d += 4 * bump(0, y - browY, 1, 9) * bump(x, 0, 58, 1) * (0.55 + 0.45 * smoothstep(4, 24, ax));
  d += 2.5 * bump(x, y - 28, 14, 10);
  d += -2.5 * bump(x, y - 19, 10, 6);
  d += -3.5 * plateau(ax - 31, y - 11, 22, 16, 0.3);
  // Hollows at the eyes' corners, so that the skin meets the lids there without a step.
  d += -5 * bump(ax - 18, y - 11, 8, 8);
  d += -2.5 * bump(ax - 45, y - 11, 7, 7);
  d += -2.5 * bump(ax - 64, y - 30, 18, 24);
  if (y < 30 && y > -34) {
    const double t = clamp01((24 - y) / 46);
    const double height = (3 + 13 * std::pow(t, 1.3)) * smoothstep(32, 22, y) * smoothstep(-34, -18, y);
    d += height * bump(x, 0, (6.5 + 4 * t) * 1.6, 1);
  }
  d += 8 * bump(x, y + 21, 10, 10);
  d += 8 * bump(ax - 13, y + 25, 8, 7);
  d += -1.5 * bump(ax - 19.5, y + 24, 3, 6);
  d += -2.5 * bump(ax - 6, y + 31, 4, 2.5);
  d += 5 * bump(ax - 45, y + 4, 28, 22);
  d += 2 * bump(ax - 49, y - 12, 12, 14);
  d += 2.5 * bump(ax - 34, y + 38, 28, 26);
  // Mouth: the dental arch, upper lip, philtrum, lower lip, the shallow groove where the lips meet, the
  // groove below the lower lip.
  const double line = HeadShape::lipLineY(x);
  d += 8 * bump(x, y + 50, 36, 28);
  d += 4 * bump(x, y - line - 2.5, 22, 5.5);
  d += -1 * bump(x, y + 40, 3.5, 9);
  d += 4.5 * bump(x, y - line + 3.5, 20, 6.5);
  d += -1.2 * bump(x, y - line, kMouthHalfWidth + 2, 2.5);
  d += -2 * bump(x, y + 67, 18, 5);
  d += 9 * bump(x, y + 84, 22, 17);
  d += 2 * bump(ax - 56, y + 70, 18, 18);
  return d;
}

// Radial relief of an ear at base point p on the side of the head: a shell standing off the head more at
// the back, a helix rim along its edge, the antihelix, the concha's bowl and the tragus. No overhangs.
double earRelief(Vec3d p) {
  const double side = smoothstep(45, 62, std::abs(p.x));
  if (side <= 0) return 0;
  const double tilt = 15 * kDegree, c = std::cos(tilt), s = std::sin(tilt);
  const double dy = p.y - 2, dz = p.z + 20;
  const double u = dy * c - dz * s;     // along the ear, up and slightly back
  const double v = -(dy * s + dz * c);  // across it, towards the back of the head
  const double nu = u / 34, nv = v / 19, rho = std::hypot(nu, nv);
  if (rho > 1.3) return 0;
  double h = (1 - smoothstep(0.5, 1.0, rho)) * (7 + 9 * smoothstep(-0.8, 0.9, nv));
  h += 3 * bump(rho - 0.85, 0, 0.13, 1) * smoothstep(-0.9, -0.2, nv);
  h += 1.8 * bump(rho - 0.6, 0, 0.1, 1) * smoothstep(-0.4, 0.3, nv);
  h += -6 * bump(u + 5, v + 1, 11, 8);
  h += 2.5 * bump(u + 5, v + 12, 4, 3.5);
  return side * h;
}

}  // namespace

HeadShape::HeadShape() {
  mouthCentre_ = frontSkinPoint(0, lipLineY(0));
}

Vec3d HeadShape::centre() {
  return kCentre;
}

// A rounded cranium over a narrower, squarer jaw: a superquadric about the centre whose half-axes
// depend on the octant (front, back, up, down) and narrow smoothly below the cheekbones.
double HeadShape::baseRadius(Vec3d d) const {
  const double below = smoothstep(-0.05, -0.7, d.y);
  const double front = smoothstep(-0.3, 0.3, d.z);
  const double a = 78 - 9 * below * front - 3 * below;
  const double c = d.z >= 0 ? 110 : 94;
  const double b = d.y >= 0 ? 124 : 70 + 34 * front;
  const double p = d.z >= 0 ? 2.7 : 2.3;
  const double q = d.y >= 0 ? 2.5 : 2.4 + 0.7 * front;
  const double xz = std::pow(std::pow(std::abs(d.x) / a, p) + std::pow(std::abs(d.z) / c, p), q / p);
  return std::pow(xz + std::pow(std::abs(d.y) / b, q), -1 / q);
}

double HeadShape::skinRadius(Vec3d d) const {
  const double rBase = baseRadius(d);
  const Vec3d base = kCentre + d * rBase;
  double r = rBase + smoothstep(10, 45, base.z) * faceRelief(base.x, base.y) + earRelief(base);
  // The neck: where the ray leaves the cylinder, counted only for rays going down.
  const double ax = d.x / kNeckHalfWidth, az = d.z / kNeckHalfDepth;
  const double ox = kCentre.x / kNeckHalfWidth, oz = (kCentre.z - kNeckAxisZ) / kNeckHalfDepth;
  const double qa = ax * ax + az * az, qb = 2 * (ax * ox + az * oz), qc = ox * ox + oz * oz - 1;
  if (qa > 1e-12) {
    const double t = std::min(400.0, (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa));
    r = smoothMax(r, t * smoothstep(-0.05, -0.45, d.y), 16);
  }
  for (int eye = 0; eye < 2; ++eye) {
    // Wherever the skin would dip into the eyeball it rides over it instead; over the lids it is lid.
    // Both fade out where the ray only grazes the sphere or the lid surface, so the skin stays continuous.
    double rClear = 0, rLid = 0, clearance = 0;
    if (sphereRadius(eye, d, kLidRadius, rClear, clearance)) r += clearance * (smoothMax(r, rClear, 2.0) - r);
    if (lidRadius(eye, d, rLid, clearance))
      r += clearance * lidZoneWeight(eye, kCentre + d * rLid) * (rLid - r);
  }
  return r;
}

Vec3d HeadShape::frontSkinPoint(double x, double y) const {
  Vec3d p{x, y, 90};
  for (int i = 0; i < 30; ++i) p = skinPoint(normalized(Vec3d{x, y, p.z} - kCentre));
  return p;
}

Vec3d HeadShape::eyeCentre(int eye) {
  return {eye == 0 ? kLeftEyeCentre.x : -kLeftEyeCentre.x, kLeftEyeCentre.y, kLeftEyeCentre.z};
}
double HeadShape::eyeballRadius() {
  return kEyeballRadius;
}
double HeadShape::corneaBulge() {
  return kCorneaBulge;
}
double HeadShape::corneaAngle() {
  return kCorneaAngle;
}

Vec3d HeadShape::lidRimPoint(int eye, bool upper, double t) {
  const double dx = (eye == 0 ? 1 : -1) * kRimHalfWidth * (2 * t - 1);
  const double angle = rimAngle(upper, t), rho = lidAxisDistance(dx);
  return eyeCentre(eye) + Vec3d{dx, rho * std::sin(angle), rho * std::cos(angle)};
}

bool HeadShape::insideEyeOpening(int eye, Vec3d p, double margin) {
  const Vec3d q = p - eyeCentre(eye);
  if (q.z < 0) return false;
  const double lateral = (eye == 0 ? 1 : -1) * q.x;
  if (std::abs(lateral) > kRimHalfWidth + margin) return false;
  const double t = clamp01((lateral + kRimHalfWidth) / (2 * kRimHalfWidth));
  const double rho = std::max(std::hypot(q.y, q.z), 1.0), angle = std::atan2(q.y, q.z);
  return angle < rimAngle(true, t) + margin / rho && angle > rimAngle(false, t) - margin / rho;
}

double HeadShape::mouthHalfWidth() {
  return kMouthHalfWidth;
}
double HeadShape::lipLineY(double x) {
  const double a = std::min(1.0, std::abs(x) / kMouthHalfWidth);
  return kMouthY + 2.0 * a * a;
}
double HeadShape::lipGap(double x) {
  const double a = std::min(1.0, std::abs(x) / kMouthHalfWidth);
  return kLipGap * std::sqrt(std::max(0.0, 1 - a * a));
}
Vec3d HeadShape::lipRimPoint(bool upper, double x) const {
  return frontSkinPoint(x, lipLineY(x) + (upper ? 1 : -1) * lipGap(x));
}

double HeadShape::neckBottomY() {
  return kNeckBottomY;
}
Vec3d HeadShape::neckRimPoint(double azimuth) const {
  double low = -89 * kDegree, high = -15 * kDegree;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (low + high);
    const Vec3d d{std::cos(mid) * std::sin(azimuth), std::sin(mid), std::cos(mid) * std::cos(azimuth)};
    (skinPoint(d).y < kNeckBottomY ? low : high) = mid;
  }
  const double phi = 0.5 * (low + high);
  return skinPoint({std::cos(phi) * std::sin(azimuth), std::sin(phi), std::cos(phi) * std::cos(azimuth)});
}

Vec3d HeadShape::jawHinge() {
  return kJawHinge;
}

MouthCavityShape::MouthCavityShape(const HeadShape& head) {
  centre_ = head.mouthCentre() + Vec3d{0, 0, -20};
  constexpr int kSamples = 48;
  for (int k = 0; k <= kSamples; ++k) {
    const double x = kMouthHalfWidth * (2.0 * k / kSamples - 1);
    const Vec3d q = head.frontSkinPoint(x, HeadShape::lipLineY(x)) - centre_;
    lip_.push_back({std::atan2(q.x, q.z), std::asin(q.y / length(q)), length(q)});
  }
}

double MouthCavityShape::ellipsoidRadius(Vec3d d) const {
  const double a = 25, b = d.y >= 0 ? 12 : 16, c = d.z >= 0 ? 14 : 30;
  return 1 / std::sqrt((d.x / a) * (d.x / a) + (d.y / b) * (d.y / b) + (d.z / c) * (d.z / c));
}

// The pocket, and in front a funnel that narrows into the lip line: the inner lips.
double MouthCavityShape::radius(Vec3d d) const {
  const double rEllipsoid = ellipsoidRadius(d);
  const double azimuth = std::atan2(d.x, d.z), elevation = std::asin(std::max(-1.0, std::min(1.0, d.y)));
  const double cornerAzimuth = lip_.back().azimuth;
  const double clamped = std::max(lip_.front().azimuth, std::min(lip_.back().azimuth, azimuth));
  size_t k = 1;
  while (k + 1 < lip_.size() && lip_[k].azimuth < clamped) ++k;
  const double a = clamp01((clamped - lip_[k - 1].azimuth) / (lip_[k].azimuth - lip_[k - 1].azimuth));
  const double lipElevation = lip_[k - 1].elevation + a * (lip_[k].elevation - lip_[k - 1].elevation);
  const double lipDistance = lip_[k - 1].distance + a * (lip_[k].distance - lip_[k - 1].distance);
  // Falling away linearly from the lip line, so that the inner lips leave the line backwards at a slant.
  const double across = clamp01(std::abs(elevation - lipElevation) / 0.45);
  const double funnel = (1 - across) * (1 - across) *
                        (1 - smoothstep(cornerAzimuth, cornerAzimuth + 0.35, std::abs(azimuth))) *
                        smoothstep(0, 0.3, d.z);
  return rEllipsoid + funnel * (lipDistance - rEllipsoid);
}

}  // namespace n3dmm
