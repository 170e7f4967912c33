#pragma once
// COMA's twelve expression kinds as sequences of the synthetic heads' expression actions: each sequence
// runs from neutral to the kind's apex and back to neutral, in each subject's own style (intensity,
// asymmetry, timing), with the gaze wandering and the occasional blink along the way.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "model/core/random.h"
#include "model/data/synthetic_heads.h"

namespace n3dmm {

constexpr size_t kExpressionKindCount = 12;

// bareteeth, cheeks_in, eyebrow, high_smile, lips_back, lips_up, mouth_down, mouth_extreme, mouth_middle,
// mouth_open, mouth_side, mouth_up (COMA's names and order).
const std::array<std::string, kExpressionKindCount>& expressionKindNames();
// Throws std::invalid_argument listing the kinds when the name is not one of them.
size_t expressionKindIndex(const std::string& name);

// How one subject performs expressions.
struct SubjectStyle {
  double intensity = 1;  // scales every apex
  double asymmetry =
      0;  // the left side does (1 + asymmetry) of a two-sided action, the right (1 - asymmetry)
  double apexTime = 0.5;  // where in the sequence (0 .. 1) the apex falls
  double sharpness = 1;   // > 1: a shorter hold at the apex
  int side = 1;           // the side mouth_side goes to (+1 the subject's left)
  std::array<std::array<double, 4>, kExpressionKindCount>
      variation{};  // per kind: factors on its main actions
  // Per kind: the coefficients of the model's expression style fields (see SyntheticHeadModel::
  // expressionStyle), about 2.5 mm RMS (before the mobility mask) at a full apex.
  std::array<std::vector<float>, kExpressionKindCount> shape;
};
SubjectStyle sampleSubjectStyle(Random& random, size_t styleFieldCount);

// One sequence's frames: the expression actions (the model's expression parameters, in its order) and
// the kind's intensity (0 at neutral, about 1 at a full apex) per frame.
struct ExpressionSequence {
  std::vector<std::vector<float>> actions;  // frames x expression parameter count
  std::vector<float> intensity;             // frames
};
// `random` draws the gaze path and the blinks of this sequence. Frame 0 and the last frame are neutral.
ExpressionSequence expressionSequence(const SyntheticHeadModel& model, size_t kind, const SubjectStyle& style,
                                      size_t frames, Random& random);

}  // namespace n3dmm
