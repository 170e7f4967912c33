#pragma once
// Sample quality of a generative model against reference meshes in correspondence (Achlioptas et al.
// 2018, Yang et al. 2019): minimum matching distance, coverage and 1-nearest-neighbour accuracy, with the
// distance between two meshes the mean per-vertex euclidean distance (the paper's error metric).
#include <torch/torch.h>

#include <cstdint>

namespace n3dmm {

// [A, V, 3] and [B, V, 3] (or flattened [A, 3V], [B, 3V]), float -> float64 [A, B]: the mean over vertices
// of the euclidean distance between vertex v of a[i] and vertex v of b[j]. Computed in blocks of pairs that
// stay in cache, on all of torch's intra-op threads. Throws std::invalid_argument on a shape mismatch.
torch::Tensor meshDistances(const torch::Tensor& a, const torch::Tensor& b);

struct SampleMetrics {
  // Mean over the reference meshes of the distance to the nearest sample (lower is better; data units).
  double minimumMatchingDistance = 0;
  // Share of the reference meshes that are the nearest reference of at least one sample (higher is better).
  double coverage = 0;
  // Leave-one-out 1-NN classification accuracy on samples and references pooled (0.5 is ideal: the two
  // sets cannot be told apart; 1 means they are separate; below 0.5, samples copy references).
  double nearestNeighbourAccuracy = 0;
};

// From the distance matrices samples x references [S, R], samples x samples [S, S] and references x
// references [R, R] (diagonals ignored). Exact ties go to the lowest index, samples before references.
// Throws std::invalid_argument on inconsistent shapes or fewer than one sample or reference.
SampleMetrics sampleMetricsFromDistances(const torch::Tensor& samplesToReferences,
                                         const torch::Tensor& samplesToSamples,
                                         const torch::Tensor& referencesToReferences);

// Both sets as for meshDistances.
SampleMetrics sampleMetrics(const torch::Tensor& samples, const torch::Tensor& references);

}  // namespace n3dmm
