#pragma once
// The paper's metric: per-vertex euclidean distance between meshes and their reconstructions, in data
// units (millimetres for the default data).
#include <cstddef>
#include <vector>

namespace n3dmm {

struct ReconstructionErrors {
  double mean = 0;                    // over every vertex of every mesh
  double std = 0;                     // of the per-vertex distances
  double median = 0;                  // of the per-vertex distances
  std::vector<float> perSample;       // mean distance of each mesh
  std::vector<float> perVertexMean;   // mean over the meshes at each vertex (the heatmap)
};

// truth and reconstruction: count * vertexCount * 3 floats in the same order.
ReconstructionErrors reconstructionErrors(const float* truth, const float* reconstruction, size_t count,
                                          size_t vertexCount);

}  // namespace n3dmm
