#pragma once
// A Gaussian mixture on the autoencoder's training codes: a sampler that follows the codes where one
// Gaussian cannot (clusters of subjects, expressions that fill only part of the space). Achlioptas et al.
// (2018) found latent mixtures the strongest point-cloud generator by MMD and coverage. Fitted by EM
// from k-means++ starts; the number of components is the one whose fit on the training codes gives the
// validation codes the highest likelihood.
#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

namespace n3dmm {

struct LatentMixture {
  torch::Tensor weights;      // [K] float64, positive, summing to 1
  torch::Tensor means;        // [K, d] float64
  torch::Tensor covariances;  // [K, d, d] float64, symmetric positive definite

  int64_t components() const { return weights.defined() ? weights.size(0) : 0; }
};

struct MixtureFitOptions {
  int maxIterations = 100;
  double tolerance = 1e-4;     // EM stops when the mean log-likelihood (nats per code) gains less than this
  int restarts = 2;            // k-means++ starts; the best training likelihood wins
  // Added to every covariance's diagonal, times the codes' mean variance: keeps a component from
  // collapsing onto a few codes.
  double regularisation = 1e-3;
  uint64_t seed = 1;
};

// Fits `components` Gaussians to codes [N, d] (float32 or float64). Throws std::invalid_argument when
// there are fewer codes than components or a code is not finite.
LatentMixture fitGaussianMixture(const torch::Tensor& codes, int components, const MixtureFitOptions& options = {});

// The mean log-density of codes [N, d] under the mixture.
double meanLogLikelihood(const LatentMixture& mixture, const torch::Tensor& codes);

struct MixtureChoice {
  LatentMixture mixture;
  std::string criterion;                         // "validation likelihood" or "BIC" (no validation codes)
  std::vector<std::pair<int, double>> scores;    // per candidate K: validation mean log-likelihood or -BIC/N
};

// Fits each candidate count on the training codes and keeps the one that scores best: the validation
// codes' mean log-likelihood, or without validation codes the Bayesian information criterion of the
// training codes. Counts with fewer than 4 (d + 1) training codes per component are skipped (1 never is).
MixtureChoice chooseGaussianMixture(const torch::Tensor& trainCodes, const torch::Tensor& validationCodes,
                                    const std::vector<int>& candidates = {1, 2, 4, 8, 16, 32, 64},
                                    const MixtureFitOptions& options = {});

// "4 components, chosen by validation likelihood (1: -20.31, 2: -19.87, 4: -19.52, 8: -19.60)".
std::string mixtureChoiceText(const MixtureChoice& choice);

// [count, d] float32 draws, deterministic in seed: a component by its weight, then its mean plus
// truncation times its Cholesky factor applied to standard normals.
torch::Tensor mixtureSamples(const LatentMixture& mixture, int64_t count, uint64_t seed, double truncation = 1.0);

// What is wrong with a mixture for latent size d ("covariance 2 is not positive definite"), or empty: the
// shapes must agree, the weights be positive and sum to 1 (within 1e-6), the covariances be symmetric
// positive definite.
std::string mixtureProblem(const LatentMixture& mixture, int64_t d);

}  // namespace n3dmm
