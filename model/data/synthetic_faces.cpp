#include "model/data/synthetic_faces.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "model/data/smooth_falloff.h"

namespace n3dmm {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

// Parameter order; identity factors first.
enum Parameter : size_t {
  kFaceWidth,
  kFaceHeight,
  kJawWidth,
  kChinLength,
  kChinProtrusion,
  kNoseLength,
  kNoseWidth,
  kNoseBridge,
  kNoseTip,
  kBrowProtrusion,
  kCheekFullness,
  kEyeSpacing,
  kLipThickness,
  kForeheadSlope,
  kIdentityCount,
  kJawOpen = kIdentityCount,
  kBlinkLeft,
  kBlinkRight,
  kSmileLeft,
  kSmileRight,
  kPucker,
  kBrowRaise,
  kGazeYaw,
  kGazePitch,
  kParameterCount
};

struct ParameterSpec {
  const char* name;
  double sigma;      // identity: prior standard deviation; expressions: 0
  double low, high;  // expressions: range
};

constexpr double kTruncation = 2.5;

const ParameterSpec kSpecs[kParameterCount] = {
    {"face_width_mm", 4, 0, 0},       {"face_height_mm", 5, 0, 0},
    {"jaw_width_mm", 5, 0, 0},        {"chin_length_mm", 3, 0, 0},
    {"chin_protrusion_mm", 3, 0, 0},  {"nose_length_mm", 3, 0, 0},
    {"nose_width_mm", 3, 0, 0},       {"nose_bridge_mm", 2, 0, 0},
    {"nose_tip_mm", 2, 0, 0},         {"brow_protrusion_mm", 2, 0, 0},
    {"cheek_fullness_mm", 2.5, 0, 0}, {"eye_spacing_mm", 3, 0, 0},
    {"lip_thickness_mm", 1.5, 0, 0},  {"forehead_slope_mm", 4, 0, 0},
    {"jaw_open_deg", 0, 0, 25},       {"blink_left", 0, 0, 1},
    {"blink_right", 0, 0, 1},         {"smile_left", 0, -1, 1},
    {"smile_right", 0, -1, 1},        {"pucker", 0, 0, 1},
    {"brow_raise", 0, -1, 1},         {"gaze_yaw_deg", 0, -30, 30},
    {"gaze_pitch_deg", 0, -20, 20},
};

// Expression geometry.
constexpr double kMouthCornerArcRadius = 20;   // smile: radius of the corner's arc
constexpr double kSmileAngle = 40 * kDegree;   // smile: arc angle at smile 1
constexpr double kSmileReach = 32;             // smile: radius of the region that follows the corner
constexpr double kPuckerAngle = 32 * kDegree;  // pucker: swing of each corner about a vertical axis
constexpr double kPuckerPivotDepth = 25;       // pucker: axis this far behind the mouth centre
constexpr double kPuckerPush = 5;              // pucker: forward push of the lips' middle (mm)
constexpr double kBrowRaiseAngle = 5 * kDegree;
const Vec3d kBrowPivot{0, 0, -20};
constexpr double kLowerLidShare = 0.2;  // share of a blink's closing done by the lower lid

double sign(double x) {
  return x < 0 ? -1 : 1;
}

Vec3d vertexOf(const Mesh& mesh, int32_t v) {
  return {mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]};
}

// The closed lips' meeting line as height against x (it curves up towards the corners), held flat
// beyond the corners.
struct MouthLine {
  std::vector<std::pair<double, double>> samples;  // (x, y), sorted by x
  double halfWidth = 0, cornerY = 0;

  MouthLine(const Mesh& mesh, const std::vector<int32_t>& line) {
    for (int32_t v : line) samples.emplace_back(vertexOf(mesh, v).x, vertexOf(mesh, v).y);
    std::sort(samples.begin(), samples.end());
    halfWidth = 0.5 * (samples.back().first - samples.front().first);
    cornerY = 0.5 * (samples.front().second + samples.back().second);
  }
  double yAt(double x) const {
    if (x <= samples.front().first || x >= samples.back().first) return cornerY;
    size_t k = 1;
    while (samples[k].first < x) ++k;
    const double a = (x - samples[k - 1].first) / (samples[k].first - samples[k - 1].first);
    return samples[k - 1].second + a * (samples[k].second - samples[k - 1].second);
  }
};

// Share of the jaw's rotation that a face vertex at p follows: 1 below the lips and along the jaw, 0 above
// them and over the skull; the boundary is sharp at the lips and widens into a broad blend over the cheeks,
// which stretch as the mouth opens. Around the mouth corners, tied to both jaws, the share tends to one
// half, which rounds the opening. The slit's lines are set apart by `lipSide` (0 upper, 1 lower, -1 not
// on a lip line).
double jawWeight(Vec3d p, const MouthLine& mouth, double hingeY, int lipSide) {
  const double ax = std::abs(p.x), half = mouth.halfWidth;
  const double line = mouth.yAt(p.x) + (hingeY - mouth.cornerY) * smoothstep(half, 78, ax);
  const double width = 2 + 16 * smoothstep(half - 6, half + 30, ax);
  const double side = lipSide >= 0 ? lipSide : smoothstep(line + width, line - width, p.y);
  const double corner = bump(ax - half, p.y - mouth.cornerY, 16, 12);
  return side + corner * (0.5 - side);
}

// Displacement of identity factor `factor` per unit at template point p (normal: the surface's outward
// normal there, zero for points off the surface; lowerSide: the jaw weight there).
Vec3d identityDisplacement(size_t factor, Vec3d p, Vec3d normal, double lowerSide, const MouthLine& mouth) {
  const double ax = std::abs(p.x), sx = sign(p.x);
  // Around each eye (eyeball, lids and the skin about them) the fields that move the eyes move it rigidly,
  // so that the lids keep fitting the eyeball.
  const double eyeRegion = plateau(ax - 32, p.y - 12, 30, 26, 0.62);
  switch (factor) {
    case kFaceWidth:  // total width changes by one unit
      return {(p.x + eyeRegion * (sx * 32 - p.x)) / 155, 0, 0};
    case kFaceHeight:  // the lower face stretches, the chin moving down by one unit
      return {0, -smoothstep(15, -100, p.y), 0};
    case kJawWidth:
      return {sx * 0.5 * bump(ax - 58, p.y + 68, 30, 32), 0, 0};
    case kChinLength:
      return {0, -bump(p.x, p.y + 92, 32, 26), 0};
    case kChinProtrusion:
      return {0, 0, bump(p.x, p.y + 86, 28, 22)};
    case kNoseLength:
      return {0, -bump(p.x, p.y + 24, 16, 22), 0};
    case kNoseWidth:
      return {sx * 0.5 * bump(ax - 13, p.y + 25, 12, 11), 0, 0};
    case kNoseBridge:
      return {0, 0, bump(p.x, p.y - 5, 9, 22)};
    case kNoseTip:
      return {0, 0, bump(p.x, p.y + 22, 12, 11)};
    case kBrowProtrusion: {
      const double browY = 31 - 0.004 * p.x * p.x;
      return {0, 0, bump(0, p.y - browY, 1, 9) * bump(p.x, 0, 58, 1)};
    }
    case kCheekFullness:
      return normal * bump(ax - 40, p.y + 28, 24, 22);
    case kEyeSpacing:  // the distance between the eyes changes by one unit
      return {sx * 0.5 * eyeRegion, 0, 0};
    case kLipThickness: {
      const double upper = (1 - lowerSide) * bump(p.x, p.y - mouth.yAt(p.x) - 3, 24, 6);
      const double lower = lowerSide * bump(p.x, p.y - mouth.yAt(p.x) + 4, 22, 7);
      return Vec3d{0, 0.4, 0.6} * upper + Vec3d{0, -0.4, 0.6} * lower;
    }
    case kForeheadSlope:
      return {0, 0, -smoothstep(35, 90, p.y)};
    default:
      throw std::logic_error("identityDisplacement: no identity factor " + std::to_string(factor));
  }
}

std::vector<Vec3d> vertexNormals(const Mesh& mesh) {
  std::vector<Vec3d> normals(mesh.vertexCount());
  for (const Triangle& t : mesh.triangles) {
    const Vec3d a = vertexOf(mesh, t[0]);
    const Vec3d n = cross(vertexOf(mesh, t[1]) - a, vertexOf(mesh, t[2]) - a);
    for (int32_t v : t) normals[v] = normals[v] + n;
  }
  for (Vec3d& n : normals) n = normalized(n);
  return normals;
}

// A lid rim as elevation angle (about the eye's horizontal axis, from +z towards +y) against x.
struct RimProfile {
  std::vector<std::pair<double, double>> samples;  // (x, angle), sorted by x

  RimProfile(const Mesh& mesh, const std::vector<int32_t>& rim, Vec3d centre) {
    for (int32_t v : rim) {
      const Vec3d q = vertexOf(mesh, v) - centre;
      samples.emplace_back(q.x, std::atan2(q.y, q.z));
    }
    std::sort(samples.begin(), samples.end());
  }
  double xLow() const { return samples.front().first; }
  double xHigh() const { return samples.back().first; }
  double angleAt(double x) const {
    if (x <= samples.front().first) return samples.front().second;
    for (size_t k = 1; k < samples.size(); ++k) {
      if (x <= samples[k].first) {
        const double a = (x - samples[k - 1].first) / (samples[k].first - samples[k - 1].first);
        return samples[k - 1].second + a * (samples[k].second - samples[k - 1].second);
      }
    }
    return samples.back().second;
  }
};

// Rotates the listed vertices about the axis (unit) through centre, each by angle times its weight.
// Written as p + (R - I)(p - centre) so that a zero angle leaves positions bit-identical.
void rotateWeighted(float* positions, const SyntheticFaceModel::WeightedVertices& set, Vec3d centre,
                    Vec3d axis, double angle) {
  if (angle == 0) return;
  const float cx = static_cast<float>(centre.x), cy = static_cast<float>(centre.y),
              cz = static_cast<float>(centre.z);
  const float kx = static_cast<float>(axis.x), ky = static_cast<float>(axis.y),
              kz = static_cast<float>(axis.z);
  const float a = static_cast<float>(angle);
  for (size_t i = 0; i < set.vertices.size(); ++i) {
    float* p = positions + 3 * static_cast<size_t>(set.vertices[i]);
    const float theta = a * set.weights[i];
    const float c = std::cos(theta) - 1, s = std::sin(theta);
    const float dx = p[0] - cx, dy = p[1] - cy, dz = p[2] - cz;
    const float along = kx * dx + ky * dy + kz * dz;
    // (R - I) d = (cos - 1)(d - k (k.d)) + sin (k x d)
    p[0] += c * (dx - kx * along) + s * (ky * dz - kz * dy);
    p[1] += c * (dy - ky * along) + s * (kz * dx - kx * dz);
    p[2] += c * (dz - kz * along) + s * (kx * dy - ky * dx);
  }
}

void addWeighted(SyntheticFaceModel::WeightedVertices& set, size_t vertex, double weight) {
  if (weight == 0) return;
  set.vertices.push_back(static_cast<int32_t>(vertex));
  set.weights.push_back(static_cast<float>(weight));
}

double truncatedNormal(Random& random) {
  for (;;) {
    const double z = random.normal();
    if (std::abs(z) <= kTruncation) return z;
  }
}

}  // namespace

SyntheticFaceModel::SyntheticFaceModel() : face_(buildFaceTemplate()) {
  for (const ParameterSpec& spec : kSpecs) parameterNames_.emplace_back(spec.name);
  const Mesh& mesh = face_.mesh;
  const size_t vertexCount = mesh.vertexCount();
  const MouthLine mouth(mesh, face_.upperLipLine);
  const double hingeY = face_.jawHinge.y;

  // Which side of the slit each lip-line vertex is on; the shared corners count as neither.
  std::vector<int> lipSide(face_.faceVertexCount, -1);
  for (int32_t v : face_.upperLipLine) lipSide[v] = 0;
  for (int32_t v : face_.lowerLipLine) lipSide[v] = lipSide[v] == 0 ? -1 : 1;
  std::vector<double> jawShare(vertexCount, 0.0);
  for (size_t v = 0; v < face_.faceVertexCount; ++v) {
    jawShare[v] = jawWeight(vertexOf(mesh, static_cast<int32_t>(v)), mouth, hingeY, lipSide[v]);
  }

  // Identity fields. Eyeballs move rigidly with their centres.
  const std::vector<Vec3d> normals = vertexNormals(mesh);
  auto eyeOf = [&](size_t v) {
    for (int eye = 0; eye < 2; ++eye) {
      if (v >= face_.eyeballFirstVertex[eye] && v < face_.eyeballFirstVertex[eye] + face_.eyeballVertexCount)
        return eye;
    }
    return -1;
  };
  identityFields_.assign(kIdentityCount, std::vector<float>(vertexCount * 3, 0.0f));
  for (size_t factor = 0; factor < kIdentityCount; ++factor) {
    for (size_t v = 0; v < vertexCount; ++v) {
      const int eye = eyeOf(v);
      const Vec3d d = eye >= 0 ? identityDisplacement(factor, face_.eyeCentres[eye], {}, 0, mouth)
                               : identityDisplacement(factor, vertexOf(mesh, static_cast<int32_t>(v)),
                                                      normals[v], jawShare[v], mouth);
      identityFields_[factor][3 * v] = static_cast<float>(d.x);
      identityFields_[factor][3 * v + 1] = static_cast<float>(d.y);
      identityFields_[factor][3 * v + 2] = static_cast<float>(d.z);
    }
  }
  auto anchor = [&](Vec3d point) {
    Anchor a{point, {}};
    for (size_t factor = 0; factor < kIdentityCount; ++factor) {
      a.displacement.push_back(identityDisplacement(factor, point, {}, 0, mouth));
    }
    return a;
  };
  jawHinge_ = anchor(face_.jawHinge);
  mouthCentre_ = anchor(face_.mouthCentre);
  for (int eye = 0; eye < 2; ++eye) eyes_[eye] = anchor(face_.eyeCentres[eye]);

  // Jaw; gaze turns whole eyeballs.
  for (size_t v = 0; v < face_.faceVertexCount; ++v) addWeighted(jaw_, v, jawShare[v]);
  for (int eye = 0; eye < 2; ++eye) {
    for (size_t i = 0; i < face_.eyeballVertexCount; ++i)
      addWeighted(eyeballs_[eye], face_.eyeballFirstVertex[eye] + i, 1);
  }

  // Lids: the upper lid closes by rotating about the eye's horizontal axis, all the way to the lower rim at
  // the rim and less towards the brow; the lower lid rises to meet it.
  for (int eye = 0; eye < 2; ++eye) {
    const Vec3d centre = face_.eyeCentres[eye];
    const RimProfile upper(mesh, face_.upperLidRims[eye], centre),
        lower(mesh, face_.lowerLidRims[eye], centre);
    for (size_t v = 0; v < face_.faceVertexCount; ++v) {
      const Vec3d q = vertexOf(mesh, static_cast<int32_t>(v)) - centre;
      if (q.x <= upper.xLow() || q.x >= upper.xHigh() || length(q) > 35 || q.z < 0) continue;
      const double angle = std::atan2(q.y, q.z), rho = std::hypot(q.y, q.z);
      const double upperAngle = upper.angleAt(q.x), lowerAngle = lower.angleAt(q.x);
      const double closing = upperAngle - lowerAngle;
      if (angle >= 0.5 * (upperAngle + lowerAngle)) {
        const double above = std::max(0.0, angle - upperAngle) * rho;
        addWeighted(upperLids_[eye], v, (1 - kLowerLidShare) * closing * (1 - smoothstep(1.5, 9, above)));
      } else {
        const double below = std::max(0.0, lowerAngle - angle) * rho;
        addWeighted(lowerLids_[eye], v, -kLowerLidShare * closing * (1 - smoothstep(1, 6, below)));
      }
    }
  }

  // Smile: each mouth corner travels along an arc up, out and back (down and forward for negative values),
  // carrying the skin around it.
  for (int side = 0; side < 2; ++side) {
    const int32_t cornerVertex = side == 0 ? face_.upperLipLine.back() : face_.upperLipLine.front();
    const Vec3d corner = vertexOf(mesh, cornerVertex);
    mouthCorners_[side] = anchor(corner);
    const double out = side == 0 ? 1 : -1;
    const Vec3d motion = normalized({0.6 * out, 0.7, -0.45});
    Vec3d towardCentre = Vec3d{0.2 * out, 0.3, -1};
    towardCentre = normalized(towardCentre - motion * dot(towardCentre, motion));
    smileOffsets_[side] = towardCentre * kMouthCornerArcRadius;
    // Rotating about this axis through the arc's centre moves the corner along +motion at first.
    smileAxes_[side] = normalized(cross(motion, towardCentre));
    for (size_t v = 0; v < face_.faceVertexCount; ++v) {
      const double distance = length(vertexOf(mesh, static_cast<int32_t>(v)) - corner);
      addWeighted(smiles_[side], v, bump(distance, 0, kSmileReach, 1));
    }
  }

  // Pucker: each half of the mouth swings forward and inward about a vertical axis behind the mouth, the
  // more so towards the corners, and the middle of the lips pushes forward.
  for (size_t v = 0; v < face_.faceVertexCount; ++v) {
    const Vec3d p = vertexOf(mesh, static_cast<int32_t>(v));
    const double ax = std::abs(p.x);
    const double share = smoothstep(0, mouth.halfWidth - 2, ax) *
                         (1 - smoothstep(mouth.halfWidth + 2, mouth.halfWidth + 22, ax)) *
                         bump(0, p.y - mouth.yAt(p.x), 1, 16);
    addWeighted(pucker_, v, p.x > 0 ? -share : share);
    addWeighted(puckerPush_, v, bump(p.x, p.y - mouth.yAt(p.x), mouth.halfWidth, 12));
  }

  // Brow raise: the brows and forehead slide up and back over the skull, the lids staying put.
  for (size_t v = 0; v < face_.faceVertexCount; ++v) {
    const Vec3d p = vertexOf(mesh, static_cast<int32_t>(v));
    addWeighted(
        brow_, v,
        smoothstep(21, 38, p.y) * (1 - smoothstep(40, 85, p.y)) * (1 - smoothstep(40, 66, std::abs(p.x))));
  }
}

size_t SyntheticFaceModel::parameterIndex(const std::string& name) const {
  for (size_t i = 0; i < parameterNames_.size(); ++i) {
    if (parameterNames_[i] == name) return i;
  }
  throw std::runtime_error("synthetic faces: no parameter named '" + name + "'");
}

std::pair<float, float> SyntheticFaceModel::parameterRange(size_t index) const {
  if (index >= kParameterCount) {
    throw std::runtime_error("synthetic faces: parameter index " + std::to_string(index) + " out of range (" +
                             std::to_string(static_cast<size_t>(kParameterCount)) + " parameters)");
  }
  const ParameterSpec& spec = kSpecs[index];
  if (index < kIdentityCount) {
    return {static_cast<float>(-kTruncation * spec.sigma), static_cast<float>(kTruncation * spec.sigma)};
  }
  return {static_cast<float>(spec.low), static_cast<float>(spec.high)};
}

std::vector<float> SyntheticFaceModel::sampleParameters(Random& random) const {
  std::vector<float> p(kParameterCount, 0.0f);
  for (size_t i = 0; i < kIdentityCount; ++i)
    p[i] = static_cast<float>(kSpecs[i].sigma * truncatedNormal(random));
  // Mouth closed about a third of the time, otherwise open anywhere up to the limit.
  p[kJawOpen] = random.uniform() < 0.35 ? 0.0f : static_cast<float>(random.uniform(0, 25));
  // Blinks (both eyes), winks (one), or the lids relaxed to slightly narrowed.
  const double eyes = random.uniform();
  if (eyes < 0.12) {
    p[kBlinkLeft] = p[kBlinkRight] = static_cast<float>(random.uniform(0.75, 1));
  } else if (eyes < 0.2) {
    const size_t closed = random.uniform() < 0.5 ? kBlinkLeft : kBlinkRight;
    p[closed] = static_cast<float>(random.uniform(0.75, 1));
    p[closed == kBlinkLeft ? kBlinkRight : kBlinkLeft] = static_cast<float>(random.uniform(0, 0.25));
  } else {
    p[kBlinkLeft] = static_cast<float>(random.uniform(0, 0.35));
    p[kBlinkRight] = static_cast<float>(random.uniform(0, 0.35));
  }
  // Smiles and frowns, roughly symmetric.
  if (random.uniform() >= 0.4) {
    const double smile = random.uniform(-0.6, 1);
    p[kSmileLeft] = static_cast<float>(std::clamp(smile + 0.15 * random.normal(), -1.0, 1.0));
    p[kSmileRight] = static_cast<float>(std::clamp(smile + 0.15 * random.normal(), -1.0, 1.0));
  }
  if (random.uniform() >= 0.75) p[kPucker] = static_cast<float>(random.uniform(0, 1));
  if (random.uniform() >= 0.4) p[kBrowRaise] = static_cast<float>(random.uniform(-1, 1));
  if (random.uniform() >= 0.3) p[kGazeYaw] = static_cast<float>(random.uniform(-30, 30));
  if (random.uniform() >= 0.3) p[kGazePitch] = static_cast<float>(random.uniform(-20, 20));
  return p;
}

Vec3d SyntheticFaceModel::anchorPosition(const Anchor& anchor, const float* parameters) const {
  Vec3d p = anchor.point;
  for (size_t factor = 0; factor < kIdentityCount; ++factor) {
    if (parameters[factor] != 0) p = p + anchor.displacement[factor] * parameters[factor];
  }
  return p;
}

Vec3d SyntheticFaceModel::eyeCentre(const float* parameters, int eye) const {
  return anchorPosition(eyes_.at(static_cast<size_t>(eye)), parameters);
}

void SyntheticFaceModel::generate(const float* parameters, float* positions) const {
  const size_t count = face_.mesh.positions.size();
  std::copy(face_.mesh.positions.begin(), face_.mesh.positions.end(), positions);
  for (size_t factor = 0; factor < kIdentityCount; ++factor) {
    const float amount = parameters[factor];
    if (amount == 0) continue;
    const float* field = identityFields_[factor].data();
    for (size_t i = 0; i < count; ++i) positions[i] += amount * field[i];
  }

  // Mouth corners, then the jaw carrying the lower lip and chin, brows, lids, gaze.
  for (int side = 0; side < 2; ++side) {
    const Vec3d centre = anchorPosition(mouthCorners_[side], parameters) + smileOffsets_[side];
    rotateWeighted(positions, smiles_[side], centre, smileAxes_[side],
                   kSmileAngle * parameters[side == 0 ? kSmileLeft : kSmileRight]);
  }
  if (parameters[kPucker] != 0) {
    const Vec3d pivot = anchorPosition(mouthCentre_, parameters) - Vec3d{0, 0, kPuckerPivotDepth};
    rotateWeighted(positions, pucker_, pivot, {0, 1, 0}, kPuckerAngle * parameters[kPucker]);
    const float push = static_cast<float>(kPuckerPush) * parameters[kPucker];
    for (size_t i = 0; i < puckerPush_.vertices.size(); ++i) {
      positions[3 * static_cast<size_t>(puckerPush_.vertices[i]) + 2] += push * puckerPush_.weights[i];
    }
  }
  rotateWeighted(positions, jaw_, anchorPosition(jawHinge_, parameters), {1, 0, 0},
                 parameters[kJawOpen] * kDegree);
  // Brows lower half as far as they rise.
  const double brow = parameters[kBrowRaise];
  rotateWeighted(positions, brow_, kBrowPivot, {1, 0, 0}, -kBrowRaiseAngle * (brow < 0 ? 0.5 * brow : brow));
  for (int eye = 0; eye < 2; ++eye) {
    const Vec3d centre = eyeCentre(parameters, eye);
    const double blink = parameters[eye == 0 ? kBlinkLeft : kBlinkRight];
    rotateWeighted(positions, upperLids_[eye], centre, {1, 0, 0}, blink);
    rotateWeighted(positions, lowerLids_[eye], centre, {1, 0, 0}, blink);
    // Gaze: yaw about y (positive looks towards +x), then pitch (positive looks up).
    rotateWeighted(positions, eyeballs_[eye], centre, {0, 1, 0}, parameters[kGazeYaw] * kDegree);
    rotateWeighted(positions, eyeballs_[eye], centre, {1, 0, 0}, -parameters[kGazePitch] * kDegree);
  }
}

Dataset generateSyntheticDataset(const SyntheticDatasetOptions& options) {
  const SyntheticFaceModel model;
  // Refuse sizes that cannot fit in memory before allocating anything.
  constexpr double kMaxPositionBytes = 8.0 * (1ull << 30);
  const double requested =
      (static_cast<double>(options.trainCount) + static_cast<double>(options.testCount)) *
      static_cast<double>(model.templateMesh().positions.size() * sizeof(float));
  if (requested > kMaxPositionBytes) {
    throw std::runtime_error(
        "synthetic dataset: " + std::to_string(options.trainCount) + " train + " +
        std::to_string(options.testCount) + " test meshes need " +
        std::to_string(static_cast<long long>(requested / (1 << 20))) + " MiB of positions, more than the " +
        std::to_string(static_cast<long long>(kMaxPositionBytes / (1 << 20))) + " MiB allowed");
  }
  Dataset dataset;
  dataset.templateMesh = model.templateMesh();
  dataset.attributeNames = model.parameterNames();
  const size_t vertexCount = dataset.vertexCount();
  const size_t parameterCount = model.parameterCount();
  Random random(options.seed);
  auto fill = [&](MeshSet& set, size_t count, const std::string& prefix) {
    set.count = count;
    set.positions.resize(count * vertexCount * 3);
    set.attributes.resize(count * parameterCount);
    set.labels.reserve(count);
    for (size_t i = 0; i < count; ++i) {
      const std::vector<float> parameters = model.sampleParameters(random);
      std::copy(parameters.begin(), parameters.end(), set.attributes.begin() + i * parameterCount);
      model.generate(parameters.data(), set.positions.data() + i * vertexCount * 3);
      set.labels.push_back(prefix + std::to_string(i));
    }
  };
  fill(dataset.train, options.trainCount, "train/");
  fill(dataset.test, options.testCount, "test/");
  dataset.description = "synthetic faces (seed " + std::to_string(options.seed) + ", " +
                        std::to_string(options.trainCount) + " train, " + std::to_string(options.testCount) +
                        " test, " + std::to_string(vertexCount) + " vertices: face and two eyeballs)";
  return dataset;
}

}  // namespace n3dmm
