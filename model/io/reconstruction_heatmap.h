#pragma once
// The per-vertex reconstruction error of one mesh, as the explorer's heatmap shows it and the exporters
// write it: the network's reconstruction (encode then decode) against the ground truth.
#include <vector>

#include "model/inference/morphable_model.h"

namespace n3dmm {

struct ReconstructionHeatmap {
  std::vector<float> code;            // the encoder's code of the truth (latent size)
  std::vector<float> reconstruction;  // V * 3, decode(code)
  std::vector<float> errors;          // V euclidean distances |reconstruction - truth|, data units
};

// truth: V * 3 positions in the model's vertex order.
ReconstructionHeatmap reconstructionHeatmap(MorphableModel& model, const float* truth);

}  // namespace n3dmm
