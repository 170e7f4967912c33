#include "model/io/reconstruction_heatmap.h"

#include "model/metrics/reconstruction_error.h"

namespace n3dmm {

ReconstructionHeatmap reconstructionHeatmap(MorphableModel& model, const float* truth) {
  ReconstructionHeatmap heatmap;
  heatmap.code = model.encode(truth, 1);
  heatmap.reconstruction = model.decode(heatmap.code.data(), 1);
  // Over one mesh the per-vertex mean is that mesh's per-vertex distance.
  heatmap.errors =
      reconstructionErrors(truth, heatmap.reconstruction.data(), 1, model.vertexCount()).perVertexMean;
  return heatmap;
}

}  // namespace n3dmm
