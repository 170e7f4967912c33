#include "model/latent/latent_mixture.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "model/core/random.h"
#include "model/latent/latent_sampling.h"

namespace n3dmm {
namespace {

constexpr double kLogTwoPi = 1.8378770664093453;
constexpr int kSeedingIterations = 10;  // Lloyd steps after k-means++ seeding, before EM

// [N, K] log N(x_n | mean_k, covariance_k) through the covariances' Cholesky factors, all components at once.
torch::Tensor componentLogDensities(const LatentMixture& mixture, const torch::Tensor& x) {
  const int64_t d = x.size(1);
  const torch::Tensor means = mixture.means.to(torch::kFloat64);
  const torch::Tensor factors = torch::linalg_cholesky(mixture.covariances.to(torch::kFloat64));  // [K, d, d]
  const torch::Tensor centred = (x.unsqueeze(0) - means.unsqueeze(1)).transpose(1, 2);       // [K, d, N]
  const torch::Tensor whitened = torch::linalg_solve_triangular(factors, centred, /*upper=*/false);
  const torch::Tensor logDeterminants = 2 * factors.diagonal(0, 1, 2).log().sum(1);           // [K]
  return (-0.5 * (whitened.square().sum(1) + static_cast<double>(d) * kLogTwoPi + logDeterminants.unsqueeze(1)))
      .t();
}

// [N, K] log(weight_k N(x_n | k)).
torch::Tensor weightedLogDensities(const LatentMixture& mixture, const torch::Tensor& x) {
  return componentLogDensities(mixture, x) + mixture.weights.to(torch::kFloat64).log().unsqueeze(0);
}

torch::Tensor asCodes(const torch::Tensor& codes, const char* what) {
  if (!codes.defined() || codes.dim() != 2 || codes.size(1) < 1) {
    throw std::invalid_argument(std::string(what) + ": expected codes of shape (N, d)");
  }
  const torch::Tensor x = codes.detach().to(torch::kCPU, torch::kFloat64).contiguous();
  if (!torch::isfinite(x).all().item<bool>()) throw std::invalid_argument(std::string(what) + ": a code is not finite");
  return x;
}

// k-means++ centres (Arthur and Vassilvitskii 2007), refined by a few Lloyd steps; returns the assignment.
torch::Tensor seedAssignment(const torch::Tensor& x, int64_t k, Random& random) {
  const int64_t n = x.size(0);
  std::vector<int64_t> centres{static_cast<int64_t>(random.below(static_cast<uint64_t>(n)))};
  torch::Tensor nearest = (x - x[centres[0]]).square().sum(1);
  while (static_cast<int64_t>(centres.size()) < k) {
    const double total = nearest.sum().item<double>();
    int64_t chosen = static_cast<int64_t>(random.below(static_cast<uint64_t>(n)));
    if (total > 0) {
      double target = random.uniform() * total;
      const double* distances = nearest.data_ptr<double>();
      for (int64_t i = 0; i < n; ++i) {
        target -= distances[i];
        if (target <= 0) {
          chosen = i;
          break;
        }
      }
    }
    centres.push_back(chosen);
    nearest = torch::minimum(nearest, (x - x[chosen]).square().sum(1));
  }
  torch::Tensor means = x.index_select(0, torch::tensor(centres, torch::kInt64));
  torch::Tensor assignment;
  for (int iteration = 0; iteration < kSeedingIterations; ++iteration) {
    assignment = torch::cdist(x, means).argmin(1);
    for (int64_t c = 0; c < k; ++c) {
      const torch::Tensor members = (assignment == c).nonzero().view(-1);
      if (members.numel() > 0) means[c] = x.index_select(0, members).mean(0);
    }
  }
  return assignment;
}

// The M step: weights, means and regularised covariances from responsibilities [N, K].
LatentMixture maximise(const torch::Tensor& x, const torch::Tensor& responsibilities, double floor) {
  const int64_t d = x.size(1);
  const torch::Tensor counts = responsibilities.sum(0).clamp_min(1e-10);  // [K]
  LatentMixture mixture;
  mixture.weights = counts / counts.sum();
  mixture.means = torch::matmul(responsibilities.t(), x) / counts.unsqueeze(1);
  const torch::Tensor centred = x.unsqueeze(0) - mixture.means.unsqueeze(1);          // [K, N, d]
  const torch::Tensor weighted = centred * responsibilities.t().unsqueeze(2);          // [K, N, d]
  mixture.covariances = torch::bmm(weighted.transpose(1, 2), centred) / counts.view({-1, 1, 1}) +
                        floor * torch::eye(d, torch::kFloat64).unsqueeze(0);
  return mixture;
}

}  // namespace

LatentMixture fitGaussianMixture(const torch::Tensor& codes, int components, const MixtureFitOptions& options) {
  const torch::Tensor x = asCodes(codes, "Gaussian mixture");
  const int64_t n = x.size(0);
  if (components < 1 || n < components) {
    throw std::invalid_argument("Gaussian mixture: " + std::to_string(components) + " components need at least as " +
                                "many codes, got " + std::to_string(n));
  }
  // The floor is relative to the codes' spread, so it means the same for every latent scale.
  const double floor = options.regularisation * std::max(1e-12, x.var(0).mean().item<double>());
  LatentMixture best;
  double bestLikelihood = -std::numeric_limits<double>::infinity();
  for (int restart = 0; restart < std::max(1, options.restarts); ++restart) {
    Random random(options.seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(restart) + 1);
    const torch::Tensor assignment = seedAssignment(x, components, random);
    LatentMixture mixture = maximise(x, torch::one_hot(assignment, components).to(torch::kFloat64), floor);
    double likelihood = -std::numeric_limits<double>::infinity();
    for (int iteration = 0; iteration < options.maxIterations; ++iteration) {
      const torch::Tensor logDensities = weightedLogDensities(mixture, x);
      const torch::Tensor logNormaliser = logDensities.logsumexp(1, /*keepdim=*/true);
      const double next = logNormaliser.mean().item<double>();
      mixture = maximise(x, (logDensities - logNormaliser).exp(), floor);
      const bool converged = next - likelihood < options.tolerance;
      likelihood = next;
      if (converged) break;
    }
    likelihood = meanLogLikelihood(mixture, x);
    if (likelihood > bestLikelihood) {
      bestLikelihood = likelihood;
      best = mixture;
    }
  }
  return best;
}

double meanLogLikelihood(const LatentMixture& mixture, const torch::Tensor& codes) {
  const torch::Tensor x = asCodes(codes, "mixture likelihood");
  return weightedLogDensities(mixture, x).logsumexp(1).mean().item<double>();
}

MixtureChoice chooseGaussianMixture(const torch::Tensor& trainCodes, const torch::Tensor& validationCodes,
                                    const std::vector<int>& candidates, const MixtureFitOptions& options) {
  const torch::Tensor train = asCodes(trainCodes, "Gaussian mixture");
  const int64_t n = train.size(0), d = train.size(1);
  const bool validate = validationCodes.defined() && validationCodes.numel() > 0;
  MixtureChoice choice;
  choice.criterion = validate ? "validation likelihood" : "BIC";
  double bestScore = -std::numeric_limits<double>::infinity();
  for (int k : candidates) {
    if (k < 1 || (k > 1 && n < 4 * k * (d + 1))) continue;
    LatentMixture mixture = fitGaussianMixture(train, k, options);
    double score = 0;
    if (validate) {
      score = meanLogLikelihood(mixture, validationCodes);
    } else {
      // -BIC / (2N): the mean log-likelihood less half the parameters' log N / N.
      const double parameters = static_cast<double>(k - 1 + k * d + k * d * (d + 1) / 2);
      score = meanLogLikelihood(mixture, train) - 0.5 * parameters * std::log(static_cast<double>(n)) / n;
    }
    choice.scores.emplace_back(k, score);
    if (score > bestScore) {
      bestScore = score;
      choice.mixture = std::move(mixture);
    }
  }
  if (choice.scores.empty()) throw std::invalid_argument("Gaussian mixture: no candidate component count");
  return choice;
}

std::string mixtureChoiceText(const MixtureChoice& choice) {
  std::string text = std::to_string(choice.mixture.components()) + " components, chosen by " + choice.criterion + " (";
  for (size_t i = 0; i < choice.scores.size(); ++i) {
    char score[48];
    std::snprintf(score, sizeof score, "%s%d: %.3f", i ? ", " : "", choice.scores[i].first, choice.scores[i].second);
    text += score;
  }
  return text + ")";
}

torch::Tensor mixtureSamples(const LatentMixture& mixture, int64_t count, uint64_t seed, double truncation) {
  const int64_t d = mixture.means.size(1);
  const torch::Tensor normals = standardNormals(count, d, seed, truncation);
  // The components come from a stream of their own, so that the normals match a Gaussian's of the same seed.
  Random random(seed ^ 0xD1B54A32D192ED03ull);
  const torch::Tensor cumulative = mixture.weights.to(torch::kFloat64).cumsum(0).contiguous();
  const torch::Tensor means = mixture.means.to(torch::kFloat64);
  std::vector<torch::Tensor> factors;
  for (int64_t c = 0; c < mixture.components(); ++c) {
    factors.push_back(torch::linalg_cholesky(mixture.covariances[c].to(torch::kFloat64)));
  }
  torch::Tensor out = torch::empty({count, d}, torch::kFloat64);
  const double* thresholds = cumulative.data_ptr<double>();
  for (int64_t i = 0; i < count; ++i) {
    const double u = random.uniform();
    int64_t c = 0;
    while (c + 1 < mixture.components() && thresholds[c] <= u) ++c;
    out[i] = means[c] + torch::matmul(factors[static_cast<size_t>(c)], normals[i]);
  }
  return out.to(torch::kFloat32);
}

std::string mixtureProblem(const LatentMixture& mixture, int64_t d) {
  if (!mixture.weights.defined() || mixture.weights.dim() != 1 || mixture.weights.size(0) < 1) {
    return "expected at least one component weight";
  }
  const int64_t k = mixture.components();
  if (!mixture.means.defined() || mixture.means.sizes() != torch::IntArrayRef({k, d})) {
    return "expected means of shape (" + std::to_string(k) + ", " + std::to_string(d) + ")";
  }
  if (!mixture.covariances.defined() || mixture.covariances.sizes() != torch::IntArrayRef({k, d, d})) {
    return "expected covariances of shape (" + std::to_string(k) + ", " + std::to_string(d) + ", " +
           std::to_string(d) + ")";
  }
  for (const torch::Tensor& values : {mixture.weights, mixture.means, mixture.covariances}) {
    if (!values.is_floating_point()) return "expected float32 or float64 values";
    if (!torch::isfinite(values).all().item<bool>()) return "a value is not finite";
  }
  if (mixture.weights.min().item<double>() <= 0) return "every weight must be positive";
  const double total = mixture.weights.to(torch::kFloat64).sum().item<double>();
  if (std::abs(total - 1) > 1e-6) return "the weights sum to " + std::to_string(total) + ", expected 1";
  for (int64_t c = 0; c < k; ++c) {
    const torch::Tensor covariance = mixture.covariances[c].to(torch::kFloat64);
    if (!torch::allclose(covariance, covariance.t(), 1e-6, 1e-9)) {
      return "covariance " + std::to_string(c) + " is not symmetric";
    }
    if (std::get<1>(torch::linalg_cholesky_ex(covariance)).item<int64_t>() != 0) {
      return "covariance " + std::to_string(c) + " is not positive definite";
    }
  }
  return "";
}

}  // namespace n3dmm
