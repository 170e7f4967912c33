#include "model/latent/latent_sampling.h"

#include <sstream>
#include <stdexcept>

#include "model/core/random.h"

namespace n3dmm {
namespace {

std::string sizesOf(const torch::Tensor& t) {
  std::ostringstream out;
  out << t.sizes();
  return out.str();
}

void requireFinite(const torch::Tensor& t, const std::string& field) {
  if (!torch::isfinite(t).all().item<bool>()) throw std::runtime_error(field + ": expected finite values");
}

}  // namespace

torch::Tensor standardNormals(int64_t count, int64_t dimension, uint64_t seed, double truncation) {
  if (count < 0 || dimension < 1) {
    throw std::invalid_argument("standardNormals: expected count >= 0 and dimension >= 1, got " +
                                std::to_string(count) + " x " + std::to_string(dimension));
  }
  if (!(truncation > 0)) throw std::invalid_argument("truncation: expected a value > 0");
  torch::Tensor out = torch::empty({count, dimension}, torch::kFloat64);
  double* values = out.data_ptr<double>();
  Random random(seed);
  for (int64_t i = 0; i < count * dimension; ++i) values[i] = truncation * random.normal();
  return out;
}

torch::Tensor gaussianFactor(const torch::Tensor& mean, const torch::Tensor& covariance) {
  if (!mean.defined() || mean.dim() != 1 || mean.size(0) < 1) {
    throw std::runtime_error("latent mean: expected shape (d), got " +
                             (mean.defined() ? sizesOf(mean) : "nothing"));
  }
  const int64_t d = mean.size(0);
  if (!covariance.defined() || covariance.sizes() != torch::IntArrayRef({d, d})) {
    throw std::runtime_error("latent covariance: expected shape (" + std::to_string(d) + ", " +
                             std::to_string(d) + "), got " +
                             (covariance.defined() ? sizesOf(covariance) : "nothing"));
  }
  const torch::Tensor m = mean.detach().to(torch::kCPU, torch::kFloat64);
  torch::Tensor c = covariance.detach().to(torch::kCPU, torch::kFloat64);
  requireFinite(m, "latent mean");
  requireFinite(c, "latent covariance");
  c = 0.5 * (c + c.t());
  torch::Tensor factor;
  const auto [cholesky, info] = torch::linalg_cholesky_ex(c);
  if (info.item<int64_t>() == 0) {
    factor = cholesky;
  } else {
    // Rank-deficient (or slightly indefinite from rounding): Q sqrt(max(lambda, 0)) is an exact factor of the
    // nearest positive semi-definite matrix.
    const auto [values, vectors] = torch::linalg_eigh(c);
    if (values.min().item<double>() < -1e-6 * std::max(1.0, values.max().item<double>())) {
      throw std::runtime_error(
          "latent covariance: expected a positive semi-definite matrix, smallest eigenvalue " +
          std::to_string(values.min().item<double>()));
    }
    factor = vectors * values.clamp_min(0).sqrt().unsqueeze(0);
  }
  return factor;
}

torch::Tensor gaussianSamples(const torch::Tensor& mean, const torch::Tensor& covariance, int64_t count,
                              uint64_t seed, double truncation) {
  const torch::Tensor factor = gaussianFactor(mean, covariance);
  const torch::Tensor m = mean.detach().to(torch::kCPU, torch::kFloat64);
  const torch::Tensor n = standardNormals(count, m.size(0), seed, truncation);
  return (m.unsqueeze(0) + torch::matmul(n, factor.t())).to(torch::kFloat32);
}

torch::Tensor pcaSamples(const PcaModel& pca, int64_t count, uint64_t seed, double truncation) {
  if (!pca.components.defined() || pca.components.dim() != 2 || !pca.variances.defined() ||
      pca.variances.dim() != 1 || pca.variances.size(0) != pca.components.size(0)) {
    throw std::runtime_error("pca: expected components (d, D) and variances (d)");
  }
  const torch::Tensor variances = pca.variances.detach().to(torch::kCPU, torch::kFloat64);
  requireFinite(variances, "pca variances");
  if (variances.min().item<double>() < 0) throw std::runtime_error("pca variances: expected values >= 0");
  const torch::Tensor n = standardNormals(count, pca.componentCount(), seed, truncation);
  const torch::Tensor codes = (n * variances.sqrt().unsqueeze(0)).to(torch::kFloat32);
  return pca.decode(codes);
}

}  // namespace n3dmm
