#pragma once
// The linear 3D Morphable Model (PCA) baseline, fitted on the same normalised, flattened training meshes.
#include <torch/torch.h>

#include <cstdint>

namespace n3dmm {

// A mesh x (flattened to D = 3 V values) is modelled as mean + sum_i c_i components[i]; the codes c are
// coordinates along orthonormal components (not whitened: code i has variance variances[i] on the data).
struct PcaModel {
  torch::Tensor mean;        // float [D]
  torch::Tensor components;  // float [d, D], orthonormal rows, by decreasing variance
  torch::Tensor variances;   // float [d], sample variance (divided by N - 1) along each component, descending
  double totalVariance = 0;  // sum of the per-value sample variances of the training data (all D directions)

  // Fits d = componentCount components on data [N, ...] (each sample flattened to D values, float or
  // double). The top eigenpairs come from the N x N Gram matrix when N < D, else from the D x D covariance;
  // the products run in float, the eigendecomposition in double. Deterministic. Throws
  // std::invalid_argument unless N >= 2, 1 <= d <= min(N - 1, D) and every value is finite.
  static PcaModel fit(const torch::Tensor& data, int64_t componentCount);

  int64_t dimension() const { return mean.numel(); }             // D
  int64_t componentCount() const { return components.size(0); }  // d

  // [B, ...] flattened to [B, D] -> codes [B, d]; throws std::invalid_argument on a size mismatch.
  torch::Tensor encode(const torch::Tensor& x) const;
  // codes [B, k] with k <= d (the leading components) -> [B, D].
  torch::Tensor decode(const torch::Tensor& codes) const;
  // variances / totalVariance: the share of the training data's variance each component explains.
  torch::Tensor explainedVarianceRatio() const;
};

}  // namespace n3dmm
