#pragma once
// Drawing latent codes: seeded standard normals, a full-covariance Gaussian (the autoencoder's training
// codes) through its Cholesky factor, and the linear 3DMM's per-component Gaussian (PCA).
#include <torch/torch.h>

#include <cstdint>

#include "model/nn/pca.h"

namespace n3dmm {

// [count, dimension] float64 standard normal draws from Random(seed), times truncation (> 0): the same
// seed gives the same codes on every platform.
torch::Tensor standardNormals(int64_t count, int64_t dimension, uint64_t seed, double truncation = 1.0);

// A float64 [d, d] factor L with L L^T = covariance: the Cholesky factor, or for a covariance that is only
// positive semi-definite (fewer codes than dimensions) its eigen-factor. Throws std::runtime_error naming
// the field when the shapes disagree, a value is not finite or the matrix is indefinite.
torch::Tensor gaussianFactor(const torch::Tensor& mean, const torch::Tensor& covariance);

// [count, d] float32 codes mean + L n, L from gaussianFactor, n from standardNormals. Throws as
// gaussianFactor.
torch::Tensor gaussianSamples(const torch::Tensor& mean, const torch::Tensor& covariance, int64_t count,
                              uint64_t seed, double truncation = 1.0);

// [count, D] float32 normalised meshes mean + sum_i c_i components[i] with c_i ~ N(0, variances[i]) (the
// 3DMM way), over every stored component. Throws std::runtime_error when the model is inconsistent.
torch::Tensor pcaSamples(const PcaModel& pca, int64_t count, uint64_t seed, double truncation = 1.0);

}  // namespace n3dmm
