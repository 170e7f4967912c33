#include "model/data/synthetic_heads.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "model/data/head_shape.h"
#include "model/data/smooth_falloff.h"

namespace n3dmm {
namespace {

// [SECTION] parameters
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;
constexpr double kTruncation = 2.5;

enum Named : size_t {
  kHeadWidth,
  kHeadLength,
  kHeadHeight,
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
  kEarSize,
  kEarProtrusion,
  kNeckWidth,
  kNamedCount
};

struct NamedSpec {
  const char* name;
  double sigma;
};
const NamedSpec kNamed[kNamedCount] = {
    {"head_width_mm", 4},      {"head_length_mm", 5},      {"head_height_mm", 4},
    {"face_width_mm", 3.5},    {"face_height_mm", 4},      {"jaw_width_mm", 4},
    {"chin_length_mm", 3},     {"chin_protrusion_mm", 3},  {"nose_length_mm", 3},
    {"nose_width_mm", 2.5},    {"nose_bridge_mm", 2},      {"nose_tip_mm", 2},
    {"brow_protrusion_mm", 2}, {"cheek_fullness_mm", 2.5}, {"eye_spacing_mm", 2.5},
    {"lip_thickness_mm", 1.5}, {"forehead_slope_mm", 4},   {"ear_size_mm", 3},
    {"ear_protrusion_mm", 3},  {"neck_width_mm", 4},
};

// Random smooth fields: factor k (1-based) has wavelength kLongestWavelength / sqrt(k) and prior sigma
// kFirstSigma * k^-kSpectrumDecay millimetres (RMS over the skin per unit).
constexpr size_t kRandomFieldCount = 48;
constexpr double kLongestWavelength = 240;
constexpr double kFirstSigma = 3.0;
constexpr double kSpectrumDecay = 1.1;
constexpr int kWavesPerField = 6;
constexpr uint64_t kFieldSeed = 0x4EAD5EEDull;  // fixed: the fields are part of the model, not the data

// Expression style: each subject performs each expression in its own way, a smooth field over the mobile
// face (not the scalp, neck or eyes) growing with the expression's intensity. Many independent fields, so
// that the styles of many sequences span many dimensions, all broad (wavelength 200 mm down to 50 mm, as
// k^-0.3), so that none makes the face lumpy.
constexpr size_t kStyleFieldCount = 96;
constexpr double kStyleLongestWavelength = 200;
constexpr uint64_t kStyleSeed = 0x57E1E5EEDull;

enum Expression : size_t {
  kJawOpen,
  kJawSide,
  kSmileLeft,
  kSmileRight,
  kPucker,
  kUpperLipRaise,
  kLowerLipDepress,
  kMouthRaise,
  kCheeksIn,
  kBrowRaise,
  kBlinkLeft,
  kBlinkRight,
  kGazeYaw,
  kGazePitch,
  kExpressionCount
};
struct ExpressionSpec {
  const char* name;
  double low, high;
};
const ExpressionSpec kExpressions[kExpressionCount] = {
    {"jaw_open_deg", 0, 32},     {"jaw_side_mm", -8, 8},      {"smile_left", -1, 1},
    {"smile_right", -1, 1},      {"pucker", -1, 1},           {"upper_lip_raise", 0, 1},
    {"lower_lip_depress", 0, 1}, {"mouth_raise", 0, 1},       {"cheeks_in", 0, 1},
    {"brow_raise", -1, 1},       {"blink_left", 0, 1},        {"blink_right", 0, 1},
    {"gaze_yaw_deg", -30, 30},   {"gaze_pitch_deg", -20, 20},
};

// Expression geometry.
constexpr double kMouthCornerArcRadius = 20;   // smile: radius of the corner's arc
constexpr double kSmileAngle = 40 * kDegree;   // smile: arc angle at smile 1
constexpr double kSmileReach = 32;             // smile: radius of the region that follows the corner
constexpr double kPuckerAngle = 30 * kDegree;  // pucker: swing of each corner about a vertical axis
constexpr double kPuckerPivotDepth = 25;       // pucker: axis this far behind the mouth centre
constexpr double kPuckerPush = 5;              // pucker: forward push of the lips' middle (mm)
constexpr double kUpperLipAngle = 15 * kDegree;
constexpr double kLowerLipAngle = 17 * kDegree;
const Vec3d kMouthRaiseOffset{0, 5, 1.5};  // mm at mouth raise 1
constexpr double kCheeksInDepth = 6;       // mm at cheeks in 1
constexpr double kBrowRaiseAngle = 5 * kDegree;
const Vec3d kBrowPivot{0, 0, -20};
constexpr double kLowerLidShare = 0.2;  // share of a blink's closing done by the lower lid

double sign(double x) {
  return x < 0 ? -1 : 1;
}

Vec3d vertexOf(const Mesh& mesh, size_t v) {
  return {mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]};
}

// The skin's outward direction at a point inside or on the head, smooth everywhere but at the centre.
Vec3d outwardAt(Vec3d p) {
  return normalized(p - HeadShape::centre());
}

// [SECTION] identity fields
// Displacement of named factor `factor` per unit at template point p.
Vec3d namedDisplacement(size_t factor, Vec3d p) {
  const double ax = std::abs(p.x), sx = sign(p.x);
  const double front = smoothstep(20, 60, p.z);
  const double line = HeadShape::lipLineY(p.x);
  const double earWeight = smoothstep(50, 66, ax) * bump(p.y - 2, p.z + 20, 48, 40);
  switch (factor) {
    case kHeadWidth:
      return {p.x / 150, 0, 0};
    case kHeadLength:
      return {0, 0, -smoothstep(-10, -110, p.z)};
    case kHeadHeight:
      return {0, smoothstep(20, 124, p.y), 0};
    case kFaceWidth:
      return {p.x / 140 * front, 0, 0};
    case kFaceHeight:
      return {0, -smoothstep(15, -100, p.y), 0};
    case kJawWidth:
      return {sx * 0.5 * bump(ax - 58, p.y + 68, 30, 32) * smoothstep(-20, 20, p.z), 0, 0};
    case kChinLength:
      return {0, -bump(p.x, p.y + 92, 32, 26) * front, 0};
    case kChinProtrusion:
      return {0, 0, bump(p.x, p.y + 86, 28, 22) * front};
    case kNoseLength:
      return {0, -bump(p.x, p.y + 24, 16, 22) * front, 0};
    case kNoseWidth:
      return {sx * 0.5 * bump(ax - 13, p.y + 25, 12, 11) * front, 0, 0};
    case kNoseBridge:
      return {0, 0, bump(p.x, p.y - 5, 9, 22) * front};
    case kNoseTip:
      return {0, 0, bump(p.x, p.y + 22, 12, 11) * front};
    case kBrowProtrusion: {
      const double browY = 31 - 0.004 * p.x * p.x;
      return {0, 0, bump(0, p.y - browY, 1, 9) * bump(p.x, 0, 58, 1) * front};
    }
    case kCheekFullness:
      return outwardAt(p) * (bump(ax - 40, p.y + 28, 24, 22) * front);
    case kEyeSpacing:
      return {sx * 0.5 * plateau(ax - 32, p.y - 12, 30, 26, 0.62) * front, 0, 0};
    case kLipThickness: {
      // Both lips pout; they part from the lip line without moving it apart.
      const double across = std::max(-1.0, std::min(1.0, (p.y - line) / 5));
      return Vec3d{0, 0.35 * across, 0.6} * (bump(p.x, p.y - line, 24, 9) * front);
    }
    case kForeheadSlope:
      return {0, 0, -smoothstep(35, 90, p.y) * smoothstep(-40, 40, p.z)};
    case kEarSize:
      return Vec3d{0, (p.y - 2) / 30, (p.z + 20) / 30} * earWeight;
    case kEarProtrusion:
      return Vec3d{sx * smoothstep(70, 88, ax), 0, 0} * earWeight;
    case kNeckWidth:
      return Vec3d{p.x / 55, 0, (p.z + 30) / 55} * smoothstep(-95, -125, p.y);
    default:
      throw std::logic_error("namedDisplacement: no named factor " + std::to_string(factor));
  }
}

// A smooth random field: a few plane waves of one wavelength in random directions.
struct RandomField {
  std::array<Vec3d, kWavesPerField> waveVectors;
  std::array<double, kWavesPerField> phases, amplitudes;
  double scale = 1;

  double at(Vec3d p) const {
    double sum = 0;
    for (int j = 0; j < kWavesPerField; ++j)
      sum += amplitudes[j] * std::cos(dot(waveVectors[j], p) + phases[j]);
    return scale * sum;
  }
};

// Field k (0-based) has wavelength longest * (k + 1)^-shortening.
std::vector<RandomField> randomFields(const Mesh& mesh, size_t skinVertexCount, size_t count, uint64_t seed,
                                      double longest, double shortening) {
  Random random(seed);
  std::vector<RandomField> fields(count);
  for (size_t k = 0; k < count; ++k) {
    const double wavenumber = 2 * kPi * std::pow(static_cast<double>(k + 1), shortening) / longest;
    RandomField& field = fields[k];
    for (int j = 0; j < kWavesPerField; ++j) {
      const Vec3d direction = normalized({random.normal(), random.normal(), random.normal()});
      field.waveVectors[j] = direction * wavenumber;
      field.phases[j] = random.uniform(0, 2 * kPi);
      field.amplitudes[j] = random.normal();
    }
    double sumSquares = 0;
    for (size_t v = 0; v < skinVertexCount; ++v) sumSquares += std::pow(field.at(vertexOf(mesh, v)), 2);
    field.scale = 1 / std::sqrt(sumSquares / static_cast<double>(skinVertexCount));
  }
  return fields;
}

// [SECTION] expression weights
// Share of the jaw's rotation that a point follows: 1 below the lips and along the jaw, 0 above them, over
// the skull and down the neck. Sharp at the lips, a broad blend over the cheeks, which stretch as the mouth
// opens; around the mouth corners, tied to both jaws, the share tends to one half.
double jawWeight(Vec3d p, int lipSide, bool cavity, double lipZ) {
  const double ax = std::abs(p.x), half = HeadShape::mouthHalfWidth();
  const double cornerY = HeadShape::lipLineY(half), hingeY = HeadShape::jawHinge().y;
  double line = HeadShape::lipLineY(p.x), width = 2;
  if (cavity) {
    // The inner lips part sharply with the lips; deeper in, the floor and most of the back wall go with
    // the jaw, blending into the palate over the wall's top, so that the wall stretches evenly.
    const double depth = std::max(0.0, lipZ - 10 - p.z);
    line += 9 * smoothstep(0, 25, depth);
    width = (depth > 0 ? 2 + 0.2 * depth : 0) + 6 * smoothstep(half - 4, half + 6, ax);
  } else {
    line += (hingeY - cornerY) * smoothstep(half, 78, ax);
    width += 16 * smoothstep(half - 6, half + 30, ax);
  }
  const double side = lipSide != 0 ? (lipSide < 0 ? 1.0 : 0.0)
                      : width > 0  ? smoothstep(line + width, line - width, p.y)
                                   : (p.y < line ? 1.0 : 0.0);
  const double corner = bump(ax - half, p.y - cornerY, 16, 12);
  const double share = side + corner * (0.5 - side);
  return cavity ? share : share * smoothstep(-15, 20, p.z) * smoothstep(-132, -102, p.y);
}

// The side of the mouth a point is on, 1 over the upper lip, 0 over the lower one, one half at the corners.
// In the cavity the side is sharp: the inner lips leave the lip line within a millimetre of each other.
double upperSide(Vec3d p, int lipSide, bool cavity) {
  if (lipSide != 0) return lipSide > 0 ? 1 : 0;
  const double line = HeadShape::lipLineY(p.x);
  return cavity ? (p.y > line ? 1.0 : 0.0) : smoothstep(line - 1.5, line + 1.5, p.y);
}

struct RimProfile {
  std::vector<std::pair<double, double>> samples;  // (x, elevation about the eye's axis), sorted by x

  RimProfile(const Mesh& mesh, const std::vector<int32_t>& rim, Vec3d centre) {
    for (int32_t v : rim) {
      const Vec3d q = vertexOf(mesh, static_cast<size_t>(v)) - centre;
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
void rotateWeighted(float* positions, const SyntheticHeadModel::WeightedVertices& set, Vec3d centre,
                    Vec3d axis, double angle) {
  if (angle == 0) return;
  const auto cx = static_cast<float>(centre.x), cy = static_cast<float>(centre.y),
             cz = static_cast<float>(centre.z);
  const auto kx = static_cast<float>(axis.x), ky = static_cast<float>(axis.y),
             kz = static_cast<float>(axis.z);
  const auto a = static_cast<float>(angle);
  for (size_t i = 0; i < set.vertices.size(); ++i) {
    float* p = positions + 3 * static_cast<size_t>(set.vertices[i]);
    const float theta = a * set.weights[i];
    const float c = std::cos(theta) - 1, s = std::sin(theta);
    const float dx = p[0] - cx, dy = p[1] - cy, dz = p[2] - cz;
    const float along = kx * dx + ky * dy + kz * dz;
    p[0] += c * (dx - kx * along) + s * (ky * dz - kz * dy);
    p[1] += c * (dy - ky * along) + s * (kz * dx - kx * dz);
    p[2] += c * (dz - kz * along) + s * (kx * dy - ky * dx);
  }
}

void translateWeighted(float* positions, const SyntheticHeadModel::WeightedVertices& set, Vec3d offset) {
  if (offset.x == 0 && offset.y == 0 && offset.z == 0) return;
  for (size_t i = 0; i < set.vertices.size(); ++i) {
    float* p = positions + 3 * static_cast<size_t>(set.vertices[i]);
    p[0] += static_cast<float>(offset.x) * set.weights[i];
    p[1] += static_cast<float>(offset.y) * set.weights[i];
    p[2] += static_cast<float>(offset.z) * set.weights[i];
  }
}

void addWeighted(SyntheticHeadModel::WeightedVertices& set, size_t vertex, double weight) {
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

// [SECTION] the model
SyntheticHeadModel::SyntheticHeadModel() : head_(buildHeadTemplate()) {
  for (const NamedSpec& spec : kNamed) parameterNames_.emplace_back(spec.name);
  for (size_t k = 1; k <= kRandomFieldCount; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "shape_%02zu_mm", k);
    parameterNames_.emplace_back(name);
  }
  firstExpression_ = parameterNames_.size();
  for (const ExpressionSpec& spec : kExpressions) parameterNames_.emplace_back(spec.name);

  lipSide_.assign(head_.mesh.vertexCount(), 0);
  for (int32_t v : head_.upperLipLine) lipSide_[v] = 1;
  for (int32_t v : head_.lowerLipLine) lipSide_[v] = lipSide_[v] == 1 ? 0 : -1;
  buildIdentityFields();
  buildStyleFields();
  buildMouthActions();
  buildEyeActions();
}

size_t SyntheticHeadModel::namedIdentityCount() const {
  return kNamedCount;
}

void SyntheticHeadModel::buildIdentityFields() {
  const Mesh& mesh = head_.mesh;
  const std::vector<RandomField> fields =
      randomFields(mesh, head_.skinVertexCount, kRandomFieldCount, kFieldSeed, kLongestWavelength, 0.5);
  auto displacement = [fields](size_t factor, Vec3d p) {
    if (factor < kNamedCount) return namedDisplacement(factor, p);
    return outwardAt(p) * fields[factor - kNamedCount].at(p);
  };
  // Around each eye (eyeball, lids and the skin about them) every field moves rigidly with the eye's
  // centre, so that the lids keep fitting the eyeball. Defined everywhere: anchors inside the head (the
  // jaw hinge, the lips' pivots) take the fields' values there.
  identityAt_ = [displacement, eyes = head_.eyeCentres](size_t factor, Vec3d p) {
    Vec3d d = displacement(factor, p);
    for (const Vec3d& c : eyes) {
      const double free = smoothstep(15, 27, length(p - c));
      if (free < 1) d = d * free + displacement(factor, c) * (1 - free);
    }
    return d;
  };
  const auto& rigidAroundEyes = identityAt_;
  identityFields_.assign(firstExpression_, std::vector<float>(mesh.vertexCount() * 3, 0.0f));
  for (size_t factor = 0; factor < firstExpression_; ++factor) {
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
      const int eye = head_.eyeballOf(v);
      const Vec3d d = rigidAroundEyes(factor, eye >= 0 ? head_.eyeCentres[eye] : vertexOf(mesh, v));
      identityFields_[factor][3 * v] = static_cast<float>(d.x);
      identityFields_[factor][3 * v + 1] = static_cast<float>(d.y);
      identityFields_[factor][3 * v + 2] = static_cast<float>(d.z);
    }
  }
}

namespace {

// How much of an expression's style a point takes: the front of the face from the brows down to the chin,
// nothing on the scalp, the neck, the ears, or about the eyes (which must keep fitting their lids).
double styleMobility(Vec3d p, const HeadTemplate& head) {
  double mobility = smoothstep(30, 65, p.z) * (1 - smoothstep(35, 60, p.y)) * smoothstep(-125, -95, p.y);
  for (int eye = 0; eye < 2; ++eye) mobility *= smoothstep(15, 27, length(p - head.eyeCentres[eye]));
  return mobility;
}

}  // namespace

void SyntheticHeadModel::buildStyleFields() {
  const Mesh& mesh = head_.mesh;
  const std::vector<RandomField> fields =
      randomFields(mesh, head_.skinVertexCount, kStyleFieldCount, kStyleSeed, kStyleLongestWavelength, 0.3);
  // Only the mobile vertices are stored: the fields are zero elsewhere.
  styleFields_.assign(kStyleFieldCount, {});
  for (size_t v = 0; v < head_.surfaceVertexCount(); ++v) {
    const Vec3d p = vertexOf(mesh, v);
    const double mobility = styleMobility(p, head_);
    if (mobility == 0) continue;
    styleVertices_.push_back(static_cast<int32_t>(v));
    for (size_t k = 0; k < kStyleFieldCount; ++k) {
      const Vec3d d = outwardAt(p) * (mobility * fields[k].at(p));
      styleFields_[k].insert(styleFields_[k].end(),
                             {static_cast<float>(d.x), static_cast<float>(d.y), static_cast<float>(d.z)});
    }
  }
}

size_t SyntheticHeadModel::styleFieldCount() const {
  return kStyleFieldCount;
}

std::vector<float> SyntheticHeadModel::expressionStyle(const std::vector<float>& coefficients) const {
  if (coefficients.size() != kStyleFieldCount) {
    throw std::runtime_error("synthetic heads: expression style needs " + std::to_string(kStyleFieldCount) +
                             " coefficients, got " + std::to_string(coefficients.size()));
  }
  std::vector<float> mobile(styleVertices_.size() * 3, 0.0f);
  for (size_t k = 0; k < kStyleFieldCount; ++k) {
    if (coefficients[k] == 0) continue;
    const float* field = styleFields_[k].data();
    for (size_t i = 0; i < mobile.size(); ++i) mobile[i] += coefficients[k] * field[i];
  }
  std::vector<float> displacement(head_.mesh.positions.size(), 0.0f);
  for (size_t i = 0; i < styleVertices_.size(); ++i) {
    std::copy(mobile.begin() + static_cast<long>(3 * i), mobile.begin() + static_cast<long>(3 * i + 3),
              displacement.begin() + 3 * static_cast<long>(styleVertices_[i]));
  }
  return displacement;
}

SyntheticHeadModel::Anchor SyntheticHeadModel::anchorAt(Vec3d point) const {
  Anchor anchor{point, {}};
  for (size_t factor = 0; factor < firstExpression_; ++factor)
    anchor.displacement.push_back(identityAt_(factor, point));
  return anchor;
}

void SyntheticHeadModel::buildMouthActions() {
  const Mesh& mesh = head_.mesh;
  const double lipZ = head_.mouthCentre.z, half = HeadShape::mouthHalfWidth();
  jawHinge_ = anchorAt(head_.jawHinge);
  mouthCentre_ = anchorAt(head_.mouthCentre);
  upperLipPivot_ = anchorAt(head_.mouthCentre + Vec3d{0, 22, -25});
  lowerLipPivot_ = anchorAt(head_.mouthCentre + Vec3d{0, -28, -25});
  for (size_t v = 0; v < head_.surfaceVertexCount(); ++v) {
    const Vec3d p = vertexOf(mesh, v);
    const bool cavity = head_.isCavity(v);
    addWeighted(jaw_, v, jawWeight(p, lipSide_[v], cavity, lipZ));
    const double line = HeadShape::lipLineY(p.x), ax = std::abs(p.x);
    const double up = upperSide(p, lipSide_[v], cavity);
    const double acrossMouth =
        (1 - smoothstep(half - 10, half + 4, ax)) * (cavity ? smoothstep(lipZ - 24, lipZ - 8, p.z) : 1);
    addWeighted(upperLip_, v, up * acrossMouth * (1 - smoothstep(0, 20, p.y - line)));
    addWeighted(lowerLip_, v, (1 - up) * acrossMouth * (1 - smoothstep(0, 22, line - p.y)));
    addWeighted(mouthRaise_, v, bump(p.x, p.y + 68, 34, 30) * smoothstep(45, 75, p.z));
    addWeighted(cheeks_, v, bump(ax - 46, p.y + 32, 18, 20) * smoothstep(35, 65, p.z) * (cavity ? 0 : 1));
    // Pucker: each half of the mouth swings about a vertical axis behind the mouth, more so towards the
    // corners, and the middle of the lips pushes forward.
    const double share = smoothstep(0, half - 2, ax) * (1 - smoothstep(half + 2, half + 22, ax)) *
                         bump(0, p.y - line, 1, 16) * smoothstep(lipZ - 40, lipZ - 15, p.z);
    addWeighted(pucker_, v, p.x > 0 ? -share : share);
    addWeighted(puckerPush_, v, bump(p.x, p.y - line, half, 12) * smoothstep(lipZ - 30, lipZ - 10, p.z));
    addWeighted(brow_, v,
                smoothstep(21, 38, p.y) * (1 - smoothstep(40, 85, p.y)) * (1 - smoothstep(40, 66, ax)) *
                    smoothstep(30, 60, p.z));
  }
  // Smile: each mouth corner travels along an arc up, out and back (down and forward for negative values),
  // carrying the skin around it.
  for (int side = 0; side < 2; ++side) {
    const int32_t cornerVertex = side == 0 ? head_.upperLipLine.back() : head_.upperLipLine.front();
    const Vec3d corner = vertexOf(mesh, static_cast<size_t>(cornerVertex));
    mouthCorners_[side] = anchorAt(corner);
    const double out = side == 0 ? 1 : -1;
    const Vec3d motion = normalized({0.6 * out, 0.7, -0.45});
    Vec3d towardCentre{0.2 * out, 0.3, -1};
    towardCentre = normalized(towardCentre - motion * dot(towardCentre, motion));
    smileOffsets_[side] = towardCentre * kMouthCornerArcRadius;
    smileAxes_[side] = normalized(cross(motion, towardCentre));
    for (size_t v = 0; v < head_.surfaceVertexCount(); ++v) {
      const double distance = length(vertexOf(mesh, v) - corner);
      addWeighted(smiles_[side], v, bump(distance, 0, kSmileReach, 1));
    }
  }
}

void SyntheticHeadModel::buildEyeActions() {
  const Mesh& mesh = head_.mesh;
  for (int eye = 0; eye < 2; ++eye) {
    eyes_[eye] = anchorAt(head_.eyeCentres[eye]);
    for (size_t i = 0; i < head_.eyeballVertexCount; ++i)
      addWeighted(eyeballs_[eye], head_.eyeballFirstVertex[eye] + i, 1);
    // The upper lid closes by rotating about the eye's horizontal axis, all the way to the lower rim at the
    // rim and less towards the brow; the lower lid rises to meet it.
    const Vec3d centre = head_.eyeCentres[eye];
    const RimProfile upper(mesh, head_.upperLidRims[eye], centre),
        lower(mesh, head_.lowerLidRims[eye], centre);
    for (size_t v = 0; v < head_.skinVertexCount; ++v) {
      const Vec3d q = vertexOf(mesh, v) - centre;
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
}

size_t SyntheticHeadModel::parameterIndex(const std::string& name) const {
  for (size_t i = 0; i < parameterNames_.size(); ++i) {
    if (parameterNames_[i] == name) return i;
  }
  throw std::runtime_error("synthetic heads: no parameter named '" + name + "'");
}

double SyntheticHeadModel::identitySigma(size_t index) const {
  if (index >= firstExpression_) {
    throw std::runtime_error("synthetic heads: parameter " + std::to_string(index) +
                             " is not an identity parameter");
  }
  if (index < kNamedCount) return kNamed[index].sigma;
  return kFirstSigma * std::pow(static_cast<double>(index - kNamedCount + 1), -kSpectrumDecay);
}

std::pair<float, float> SyntheticHeadModel::parameterRange(size_t index) const {
  if (index >= parameterNames_.size()) {
    throw std::runtime_error("synthetic heads: parameter index " + std::to_string(index) + " out of range (" +
                             std::to_string(parameterNames_.size()) + " parameters)");
  }
  if (index < firstExpression_) {
    const double limit = kTruncation * identitySigma(index);
    return {static_cast<float>(-limit), static_cast<float>(limit)};
  }
  const ExpressionSpec& spec = kExpressions[index - firstExpression_];
  return {static_cast<float>(spec.low), static_cast<float>(spec.high)};
}

void SyntheticHeadModel::sampleIdentity(Random& random, float* parameters) const {
  for (size_t i = 0; i < firstExpression_; ++i)
    parameters[i] = static_cast<float>(identitySigma(i) * truncatedNormal(random));
}

Vec3d SyntheticHeadModel::anchorPosition(const Anchor& anchor, const float* parameters) const {
  Vec3d p = anchor.point;
  for (size_t factor = 0; factor < firstExpression_; ++factor) {
    if (parameters[factor] != 0) p = p + anchor.displacement[factor] * parameters[factor];
  }
  return p;
}

Vec3d SyntheticHeadModel::eyeCentre(const float* parameters, int eye) const {
  return anchorPosition(eyes_.at(static_cast<size_t>(eye)), parameters);
}

void SyntheticHeadModel::generate(const float* parameters, float* positions) const {
  generateIdentity(parameters, positions);
  applyExpression(parameters, positions);
}

void SyntheticHeadModel::generateIdentity(const float* parameters, float* positions) const {
  const size_t count = head_.mesh.positions.size();
  std::copy(head_.mesh.positions.begin(), head_.mesh.positions.end(), positions);
  for (size_t factor = 0; factor < firstExpression_; ++factor) {
    const float amount = parameters[factor];
    if (amount == 0) continue;
    const float* field = identityFields_[factor].data();
    for (size_t i = 0; i < count; ++i) positions[i] += amount * field[i];
  }
}

void SyntheticHeadModel::applyExpression(const float* parameters, float* positions) const {
  const float* e = parameters + firstExpression_;
  // Mouth corners and lips first, then the jaw carrying the lower face, then brows, lids and gaze.
  for (int side = 0; side < 2; ++side) {
    const Vec3d centre = anchorPosition(mouthCorners_[side], parameters) + smileOffsets_[side];
    rotateWeighted(positions, smiles_[side], centre, smileAxes_[side],
                   kSmileAngle * e[side == 0 ? kSmileLeft : kSmileRight]);
  }
  if (e[kPucker] != 0) {
    const Vec3d pivot = anchorPosition(mouthCentre_, parameters) - Vec3d{0, 0, kPuckerPivotDepth};
    rotateWeighted(positions, pucker_, pivot, {0, 1, 0}, kPuckerAngle * e[kPucker]);
    translateWeighted(positions, puckerPush_, {0, 0, kPuckerPush * e[kPucker]});
  }
  rotateWeighted(positions, upperLip_, anchorPosition(upperLipPivot_, parameters), {1, 0, 0},
                 -kUpperLipAngle * e[kUpperLipRaise]);
  rotateWeighted(positions, lowerLip_, anchorPosition(lowerLipPivot_, parameters), {1, 0, 0},
                 kLowerLipAngle * e[kLowerLipDepress]);
  translateWeighted(positions, mouthRaise_, kMouthRaiseOffset * e[kMouthRaise]);
  // Cheeks in: each cheek is drawn towards the midline.
  if (e[kCheeksIn] != 0) {
    for (size_t i = 0; i < cheeks_.vertices.size(); ++i) {
      float* p = positions + 3 * static_cast<size_t>(cheeks_.vertices[i]);
      p[0] -= static_cast<float>(sign(p[0]) * kCheeksInDepth * e[kCheeksIn]) * cheeks_.weights[i];
    }
  }
  rotateWeighted(positions, jaw_, anchorPosition(jawHinge_, parameters), {1, 0, 0}, e[kJawOpen] * kDegree);
  translateWeighted(positions, jaw_, {e[kJawSide], 0, 0});
  // Brows lower half as far as they rise.
  const double brow = e[kBrowRaise];
  rotateWeighted(positions, brow_, kBrowPivot, {1, 0, 0}, -kBrowRaiseAngle * (brow < 0 ? 0.5 * brow : brow));
  for (int eye = 0; eye < 2; ++eye) {
    const Vec3d centre = eyeCentre(parameters, eye);
    const double blink = e[eye == 0 ? kBlinkLeft : kBlinkRight];
    rotateWeighted(positions, upperLids_[eye], centre, {1, 0, 0}, blink);
    rotateWeighted(positions, lowerLids_[eye], centre, {1, 0, 0}, blink);
    // Gaze: yaw about y (positive looks towards +x), then pitch (positive looks up).
    rotateWeighted(positions, eyeballs_[eye], centre, {0, 1, 0}, e[kGazeYaw] * kDegree);
    rotateWeighted(positions, eyeballs_[eye], centre, {1, 0, 0}, -e[kGazePitch] * kDegree);
  }
}

}  // namespace n3dmm
