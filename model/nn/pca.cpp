#include "model/nn/pca.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "model/core/random.h"
#include "model/nn/cpu_parallel.h"

namespace n3dmm {
namespace {

// Rows per tile of the parallel products: large enough for BLAS to run at full speed, small enough that
// both threads get many tiles.
constexpr int64_t kTileRows = 256;

// a b on all of torch's threads, by tiles of a's rows (BLAS runs single-threaded inside the tiles).
torch::Tensor parallelProduct(const torch::Tensor& a, const torch::Tensor& b) {
  torch::Tensor out = torch::empty({a.size(0), b.size(1)}, a.options());
  const int64_t tiles = (a.size(0) + kTileRows - 1) / kTileRows;
  parallelChunks(tiles, 1, [&](int64_t begin, int64_t end) {
    for (int64_t t = begin; t < end; ++t) {
      const int64_t first = t * kTileRows, rows = std::min(kTileRows, a.size(0) - first);
      torch::Tensor target = out.narrow(0, first, rows);
      at::mm_out(target, a.narrow(0, first, rows), b);
    }
  });
  return out;
}

// a a^T on all threads: only the tiles on and above the diagonal are multiplied, the rest mirrored.
torch::Tensor symmetricProduct(const torch::Tensor& a) {
  const int64_t n = a.size(0), tiles = (n + kTileRows - 1) / kTileRows;
  std::vector<std::pair<int64_t, int64_t>> pairs;
  for (int64_t i = 0; i < tiles; ++i) {
    for (int64_t j = i; j < tiles; ++j) pairs.emplace_back(i, j);
  }
  auto rowsOf = [&](int64_t tile) { return std::min(kTileRows, n - tile * kTileRows); };
  torch::Tensor out = torch::empty({n, n}, a.options());
  parallelChunks(static_cast<int64_t>(pairs.size()), 1, [&](int64_t begin, int64_t end) {
    for (int64_t p = begin; p < end; ++p) {
      const auto [i, j] = pairs[static_cast<size_t>(p)];
      torch::Tensor target = out.narrow(0, i * kTileRows, rowsOf(i)).narrow(1, j * kTileRows, rowsOf(j));
      at::mm_out(target, a.narrow(0, i * kTileRows, rowsOf(i)), a.narrow(0, j * kTileRows, rowsOf(j)).t());
    }
  });
  for (const auto& [i, j] : pairs) {
    if (i == j) continue;
    out.narrow(0, j * kTileRows, rowsOf(j))
        .narrow(1, i * kTileRows, rowsOf(i))
        .copy_(out.narrow(0, i * kTileRows, rowsOf(i)).narrow(1, j * kTileRows, rowsOf(j)).t());
  }
  return out;
}

struct Eigenpairs {
  torch::Tensor values;   // double [count], descending
  torch::Tensor vectors;  // double [n, count], orthonormal columns
};

Eigenpairs fullEigenpairs(const torch::Tensor& s, int64_t count) {
  const auto [values, vectors] = torch::linalg_eigh(s);  // ascending
  const int64_t n = s.size(0);
  return {values.narrow(0, n - count, count).flip(0), vectors.narrow(1, n - count, count).flip(1)};
}

// The top eigenpairs of the symmetric positive semi-definite s by block subspace iteration with
// Rayleigh-Ritz, which costs O(n^2 (2 count)) per step where a full decomposition costs O(n^3); falls back
// to the full decomposition when the block is a large part of n or convergence is slow (flat spectra).
Eigenpairs topEigenpairs(const torch::Tensor& s, int64_t count) {
  const int64_t n = s.size(0);
  const int64_t block = std::min(n, count + std::max<int64_t>(count, 16));
  if (3 * block >= n) return fullEigenpairs(s, count);

  Random random(0x5eed);
  torch::Tensor start = torch::empty({n, block}, s.options());
  double* values = start.data_ptr<double>();
  for (int64_t k = 0; k < n * block; ++k) values[k] = random.normal();
  torch::Tensor q = std::get<0>(torch::linalg_qr(start));
  const int64_t maxIterations = std::max<int64_t>(50, 2 * n / block);
  for (int64_t iteration = 0; iteration < maxIterations; ++iteration) {
    const torch::Tensor z = parallelProduct(s, q);
    torch::Tensor h = q.t().mm(z);
    h = 0.5 * (h + h.t());
    const auto [ritzAscending, rotationAscending] = torch::linalg_eigh(h);
    const torch::Tensor ritz = ritzAscending.flip(0), rotation = rotationAscending.flip(1);
    const torch::Tensor vectors = q.mm(rotation), images = z.mm(rotation);
    const double largest = ritz[0].item<double>();
    const torch::Tensor residual =
        (images.narrow(1, 0, count) - vectors.narrow(1, 0, count) * ritz.narrow(0, 0, count)).norm(2, {0});
    // Residuals at the rounding level of a float-derived matrix: the vectors are as exact as the data allows.
    if (largest <= 0 || residual.max().item<double>() <= 1e-9 * largest) {
      return {ritz.narrow(0, 0, count).clamp_min(0), vectors.narrow(1, 0, count)};
    }
    q = std::get<0>(torch::linalg_qr(images));
  }
  return fullEigenpairs(s, count);
}

// Orthonormalises the columns in order (they are orthogonal up to rounding already) and fixes each one's
// sign so that its largest entry is positive: the same data gives the same components.
torch::Tensor canonicalColumns(const torch::Tensor& columns) {
  const auto [q, r] = torch::linalg_qr(columns);
  torch::Tensor result = q * torch::where(r.diagonal() >= 0, 1.0, -1.0);
  const torch::Tensor largest = result.abs().argmax(0, true);
  return result * torch::where(result.gather(0, largest) >= 0, 1.0, -1.0);
}

}  // namespace

PcaModel PcaModel::fit(const torch::Tensor& data, int64_t componentCount) {
  if (data.dim() < 2 || data.size(0) < 2 || !data.is_floating_point()) {
    throw std::invalid_argument("PCA: expected floating-point data [N, ...] with N >= 2 samples, got " +
                                c10::str(data.sizes()));
  }
  const int64_t n = data.size(0), d = data.numel() / n;
  if (d < 1 || componentCount < 1 || componentCount > std::min(n - 1, d)) {
    throw std::invalid_argument("PCA: components must be in 1.." + std::to_string(std::min(n - 1, d)) +
                                " for " + std::to_string(n) + " samples of " + std::to_string(d) +
                                " values, got " + std::to_string(componentCount));
  }
  const torch::Tensor x = data.reshape({n, d}).to(torch::kFloat32).contiguous();
  if (!torch::isfinite(x).all().item<bool>())
    throw std::invalid_argument("PCA: the data holds NaN or infinite values");
  useSingleThreadedBlas();

  PcaModel model;
  model.mean = x.mean(0);
  const torch::Tensor centred = x - model.mean;
  const bool gram = n < d;  // the smaller of the two symmetric products has the same non-zero spectrum
  const torch::Tensor product =
      (gram ? symmetricProduct(centred) : symmetricProduct(centred.t())).to(torch::kFloat64);
  model.totalVariance = product.trace().item<double>() / static_cast<double>(n - 1);
  const Eigenpairs top = topEigenpairs(product, componentCount);
  // Gram eigenvectors u map to components centred^T u (norm sqrt(eigenvalue)); canonicalColumns normalises.
  const torch::Tensor directions =
      gram ? parallelProduct(centred.t(), top.vectors.to(torch::kFloat32)).to(torch::kFloat64) : top.vectors;
  model.components = canonicalColumns(directions).t().to(torch::kFloat32).contiguous();
  model.variances = (top.values / static_cast<double>(n - 1)).to(torch::kFloat32);
  return model;
}

torch::Tensor PcaModel::encode(const torch::Tensor& x) const {
  if (x.dim() < 1 || x.size(0) < 1 || x.numel() != x.size(0) * dimension()) {
    throw std::invalid_argument("PCA encode: expected [B, ...] with " + std::to_string(dimension()) +
                                " values per sample, got " + c10::str(x.sizes()));
  }
  return (x.reshape({x.size(0), dimension()}).to(mean.scalar_type()) - mean).mm(components.t());
}

torch::Tensor PcaModel::decode(const torch::Tensor& codes) const {
  if (codes.dim() != 2 || codes.size(1) < 1 || codes.size(1) > componentCount()) {
    throw std::invalid_argument("PCA decode: expected codes [B, k] with 1 <= k <= " +
                                std::to_string(componentCount()) + ", got " + c10::str(codes.sizes()));
  }
  return codes.to(mean.scalar_type()).mm(components.narrow(0, 0, codes.size(1))) + mean;
}

torch::Tensor PcaModel::explainedVarianceRatio() const {
  if (!(totalVariance > 0)) return torch::zeros_like(variances, torch::kFloat64);
  return variances.to(torch::kFloat64) / totalVariance;
}

}  // namespace n3dmm
