#include "model/data/expression_sequences.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace n3dmm {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct ApexAction {
  const char* action;
  double value;
  bool twoSided;  // scaled by the subject's asymmetry (left and right parts)
};

// The apex of every kind, as values of the model's expression actions (unlisted actions stay 0). The
// first four actions of a kind vary per subject (SubjectStyle::variation).
const std::vector<std::vector<ApexAction>>& apexTable() {
  static const std::vector<std::vector<ApexAction>> table = {
      /* bareteeth */ {{"upper_lip_raise", 1.0, false},
                       {"lower_lip_depress", 0.9, false},
                       {"pucker", -0.7, false},
                       {"jaw_open_deg", 5, false},
                       {"smile_left", 0.25, true},
                       {"smile_right", 0.25, true}},
      /* cheeks_in */
      {{"cheeks_in", 1.0, false},
       {"pucker", 0.45, false},
       {"jaw_open_deg", 2, false},
       {"brow_raise", 0.1, false}},
      /* eyebrow */ {{"brow_raise", 1.0, false}, {"jaw_open_deg", 1, false}, {"mouth_raise", 0.05, false}},
      /* high_smile */
      {{"smile_left", 1.0, true},
       {"smile_right", 1.0, true},
       {"jaw_open_deg", 7, false},
       {"upper_lip_raise", 0.35, false},
       {"blink_left", 0.3, true},
       {"blink_right", 0.3, true}},
      /* lips_back */
      {{"pucker", -1.0, false},
       {"smile_left", 0.15, true},
       {"smile_right", 0.15, true},
       {"jaw_open_deg", 1, false}},
      /* lips_up */
      {{"upper_lip_raise", 0.7, false},
       {"mouth_raise", 0.7, false},
       {"pucker", 0.35, false},
       {"brow_raise", 0.1, false}},
      /* mouth_down */
      {{"smile_left", -1.0, true},
       {"smile_right", -1.0, true},
       {"lower_lip_depress", 0.35, false},
       {"mouth_raise", 0.4, false},
       {"brow_raise", -0.3, false}},
      /* mouth_extreme */
      {{"jaw_open_deg", 32, false},
       {"pucker", -0.6, false},
       {"upper_lip_raise", 0.5, false},
       {"lower_lip_depress", 0.6, false},
       {"brow_raise", 0.5, false}},
      /* mouth_middle */
      {{"pucker", 1.0, false},
       {"jaw_open_deg", 4, false},
       {"cheeks_in", 0.2, false},
       {"mouth_raise", 0.1, false}},
      /* mouth_open */
      {{"jaw_open_deg", 24, false},
       {"brow_raise", 0.2, false},
       {"lower_lip_depress", 0.15, false},
       {"upper_lip_raise", 0.1, false}},
      /* mouth_side */
      {{"jaw_side_mm", 7, false},
       {"jaw_open_deg", 4, false},
       {"pucker", -0.2, false},
       {"smile_left", 0.3, false}},
      /* mouth_up */
      {{"mouth_raise", 1.0, false},
       {"upper_lip_raise", 0.15, false},
       {"smile_left", -0.2, true},
       {"smile_right", -0.2, true}},
  };
  return table;
}

double clampTo(std::pair<float, float> range, double value) {
  return std::max(static_cast<double>(range.first), std::min(static_cast<double>(range.second), value));
}

// 0 at t = 0 and t = 1, 1 at the subject's apex time; smooth.
double envelope(double t, const SubjectStyle& style) {
  const double warp = std::pow(std::max(0.0, std::min(1.0, t)), std::log(0.5) / std::log(style.apexTime));
  return std::pow(std::sin(kPi * warp), 2 * style.sharpness);
}

}  // namespace

const std::array<std::string, kExpressionKindCount>& expressionKindNames() {
  static const std::array<std::string, kExpressionKindCount> names = {
      "bareteeth",  "cheeks_in",     "eyebrow",      "high_smile", "lips_back",  "lips_up",
      "mouth_down", "mouth_extreme", "mouth_middle", "mouth_open", "mouth_side", "mouth_up"};
  return names;
}

size_t expressionKindIndex(const std::string& name) {
  const auto& names = expressionKindNames();
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  std::string known;
  for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown expression '" + name + "' (expected one of " + known + ")");
}

SubjectStyle sampleSubjectStyle(Random& random, size_t styleFieldCount) {
  SubjectStyle style;
  style.intensity = random.uniform(0.75, 1.1);
  style.asymmetry = random.uniform(-0.25, 0.25);
  style.apexTime = random.uniform(0.38, 0.62);
  style.sharpness = random.uniform(0.7, 1.6);
  style.side = random.uniform() < 0.5 ? -1 : 1;
  for (auto& kind : style.variation) {
    for (double& factor : kind) factor = std::max(0.5, 1 + 0.18 * random.normal());
  }
  // Sigma falls slowly (k^-0.35) over fields of shortening wavelength: broad, with a long tail.
  for (auto& coefficients : style.shape) {
    coefficients.resize(styleFieldCount);
    for (size_t k = 0; k < styleFieldCount; ++k) {
      coefficients[k] =
          static_cast<float>(0.8 * random.normal() * std::pow(static_cast<double>(k + 1), -0.35));
    }
  }
  return style;
}

ExpressionSequence expressionSequence(const SyntheticHeadModel& model, size_t kind, const SubjectStyle& style,
                                      size_t frames, Random& random) {
  if (kind >= kExpressionKindCount)
    throw std::invalid_argument("expressionSequence: no kind " + std::to_string(kind));
  if (frames < 3)
    throw std::invalid_argument("expressionSequence: expected at least 3 frames, got " +
                                std::to_string(frames));
  const size_t first = model.identityCount(), count = model.parameterCount() - first;
  // Gaze: a slow wander of random phase; blinks: none, one or two, never on the first or last frames.
  const double yawAmplitude = random.uniform(5, 25), pitchAmplitude = random.uniform(3, 12);
  const double yawPhase = random.uniform(0, 2 * kPi), pitchPhase = random.uniform(0, 2 * kPi);
  const double yawCycles = random.uniform(0.5, 1.5), pitchCycles = random.uniform(0.5, 1.5);
  std::vector<double> blinkCentres;
  const double blinks = random.uniform();
  for (int b = 0; b < (blinks < 0.4 ? 0 : blinks < 0.85 ? 1 : 2); ++b) {
    blinkCentres.push_back(3 + random.uniform() * static_cast<double>(frames - 7));
  }
  ExpressionSequence sequence;
  for (size_t f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / static_cast<double>(frames - 1);
    const bool end = f == 0 || f + 1 == frames;  // exactly neutral, not merely close
    const double s = end ? 0 : envelope(t, style);
    std::vector<double> action(count, 0.0);
    const auto& apex = apexTable()[kind];
    for (size_t a = 0; a < apex.size(); ++a) {
      const size_t index = model.parameterIndex(apex[a].action) - first;
      double value = apex[a].value * style.intensity * (a < 4 ? style.variation[kind][a] : 1);
      if (apex[a].twoSided) {
        const bool left = std::string(apex[a].action).find("left") != std::string::npos;
        value *= left ? 1 + style.asymmetry : 1 - style.asymmetry;
      }
      if (std::string(apex[a].action) == "jaw_side_mm") value *= style.side;
      if (kind == expressionKindIndex("mouth_side") && std::string(apex[a].action) == "smile_left" &&
          style.side < 0) {
        action[model.parameterIndex("smile_right") - first] += value * s;
        continue;
      }
      action[index] += value * s;
    }
    const double wander = end ? 0 : std::sqrt(std::sin(kPi * t));
    action[model.parameterIndex("gaze_yaw_deg") - first] +=
        wander * yawAmplitude * std::sin(2 * kPi * yawCycles * t + yawPhase);
    action[model.parameterIndex("gaze_pitch_deg") - first] +=
        wander * pitchAmplitude * std::sin(2 * kPi * pitchCycles * t + pitchPhase);
    for (double centre : blinkCentres) {
      const double u = (static_cast<double>(f) - centre) / 2.2;  // a blink lasts about four frames
      const double closed = std::pow(std::max(0.0, 1 - u * u), 2);
      for (const char* eye : {"blink_left", "blink_right"}) {
        double& value = action[model.parameterIndex(eye) - first];
        value = std::max(value, closed);
      }
    }
    std::vector<float> out(count);
    for (size_t i = 0; i < count; ++i)
      out[i] = static_cast<float>(clampTo(model.parameterRange(first + i), action[i]));
    sequence.actions.push_back(std::move(out));
    sequence.intensity.push_back(static_cast<float>(s * style.intensity));
  }
  return sequence;
}

}  // namespace n3dmm
