#pragma once
// Named directions in latent space, one per attribute the dataset records (jaw opening, nose length, ...):
// fitted by regressing the training codes on the attributes, offered as sliders that move a code along them.
#include <cstddef>
#include <string>
#include <vector>

namespace n3dmm {

struct SemanticDirection {
  std::string name;  // the attribute's name, e.g. "jaw_open_deg"
  // d: change of the code per unit of the attribute with the other attributes held (joint regression of the
  // codes on the attributes): the way a slider moves the code.
  std::vector<float> direction;
  // The attribute read off a code, readoutIntercept + readout . code: its least-squares prediction from the
  // codes, the way a slider shows the code. Empty in files written before readouts were stored
  // (deriveReadout stands in).
  std::vector<float> readout;
  float readoutIntercept = 0;
  float mean = 0, low = 0, high = 0;  // the attribute over the training set: mean, min, max
  // How much of the attribute the codes determine: the r2 of its linear least-squares prediction from the
  // codes (quality, for the UI to sort or hide poor ones; about d / count for an unrelated attribute).
  float r2 = 0;
};

// Joint least-squares regression of codes [count, latentSize] on attributes [count, names.size()] with an
// intercept, ridge-regularised lightly so that collinear attributes don't blow up; constant attributes are
// skipped, the others come in the order of names. Throws std::runtime_error on count < 2, latentSize < 1,
// empty or repeated names and non-finite values.
std::vector<SemanticDirection> fitSemanticDirections(const float* codes, size_t count, int latentSize,
                                                     const float* attributes,
                                                     const std::vector<std::string>& names);

// How far beyond each end of the training range an attribute slider reaches, as a fraction of the range: a
// readout is a least-squares prediction, so a code at the edge of the data can read a little beyond it.
constexpr float kAttributeSliderMargin = 0.25f;

// The attribute the code shows: readoutIntercept + readout . code. Throws when the sizes differ.
float readAttribute(const std::vector<float>& code, const SemanticDirection& direction);

// The code moved so that it reads `value`: along `direction` as far as the readout needs, or, where the two
// barely agree (readout . direction below kMinimumReadoutGain, a weakly determined attribute), along the
// readout itself, which changes the other attributes too. Throws when the sizes differ.
constexpr float kMinimumReadoutGain = 0.05f;
std::vector<float> withAttribute(const std::vector<float>& code, const SemanticDirection& direction,
                                 float value);

// A readout for a direction fitted without one (older files): one unit per step along the direction, the
// attribute's mean at meanCode. Throws when the sizes differ.
void deriveReadout(SemanticDirection& direction, const std::vector<float>& meanCode);

}  // namespace n3dmm
