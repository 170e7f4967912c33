#pragma once
// Named directions in latent space, one per attribute the dataset records (jaw opening, nose length, ...):
// fitted by regressing the training codes on the attributes, offered as sliders that move a code along them.
#include <cstddef>
#include <string>
#include <vector>

namespace n3dmm {

struct SemanticDirection {
  std::string name;  // the attribute's name, e.g. "jaw_open_deg"
  std::vector<float>
      direction;  // d: change of the code per unit of the attribute (joint regression coefficient)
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

// code + amount * direction.direction: the code moved by `amount` units of the attribute. Throws when the
// sizes differ.
std::vector<float> moveAlong(const std::vector<float>& code, const SemanticDirection& direction,
                             float amount);

}  // namespace n3dmm
