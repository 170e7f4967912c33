#include "model/metrics/sample_metrics.h"

#include <ATen/Parallel.h>

#include <limits>
#include <stdexcept>
#include <string>

namespace n3dmm {
namespace {

// Rows of a times columns of b per block: a [4, 32, V, 3] float difference is 7.8 MB for 5,078 vertices;
// smaller blocks spend more in per-operation overhead than they gain in cache.
constexpr int64_t kRowBlock = 4;
constexpr int64_t kColumnBlock = 32;

torch::Tensor asMeshes(const torch::Tensor& x, const char* name) {
  if (x.dim() == 3 && x.size(2) == 3) return x.to(torch::kFloat32).contiguous();
  if (x.dim() == 2 && x.size(1) % 3 == 0)
    return x.to(torch::kFloat32).reshape({x.size(0), -1, 3}).contiguous();
  throw std::invalid_argument(std::string("meshDistances: ") + name + " must be [N, V, 3] or [N, 3V]");
}

void requireSquare(const torch::Tensor& m, int64_t n, const char* name) {
  if (m.dim() != 2 || m.size(0) != n || m.size(1) != n) {
    throw std::invalid_argument(std::string("sampleMetrics: ") + name + " must be " + std::to_string(n) +
                                " x " + std::to_string(n));
  }
}

}  // namespace

torch::Tensor meshDistances(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor x = asMeshes(a, "a");
  const torch::Tensor y = asMeshes(b, "b");
  if (x.size(1) != y.size(1)) {
    throw std::invalid_argument("meshDistances: " + std::to_string(x.size(1)) + " vertices against " +
                                std::to_string(y.size(1)));
  }
  const int64_t rows = x.size(0), columns = y.size(0);
  torch::Tensor out = torch::empty({rows, columns}, torch::kFloat64);
  if (rows == 0 || columns == 0) return out;
  c10::InferenceMode inference;
  const int64_t rowBlocks = (rows + kRowBlock - 1) / kRowBlock;
  // One block row per task: inside parallel_for torch's operations run on the calling thread, so the blocks
  // themselves are the parallelism and each one's temporaries stay in that core's cache.
  at::parallel_for(0, rowBlocks, 1, [&](int64_t first, int64_t last) {
    for (int64_t block = first; block < last; ++block) {
      const int64_t r0 = block * kRowBlock, r1 = std::min(rows, r0 + kRowBlock);
      const torch::Tensor xs = x.slice(0, r0, r1).unsqueeze(1);
      for (int64_t c0 = 0; c0 < columns; c0 += kColumnBlock) {
        const int64_t c1 = std::min(columns, c0 + kColumnBlock);
        const torch::Tensor distances =
            (xs - y.slice(0, c0, c1).unsqueeze(0)).square_().sum(3).sqrt_().to(torch::kFloat64).mean(2);
        out.slice(0, r0, r1).slice(1, c0, c1).copy_(distances);
      }
    }
  });
  return out;
}

SampleMetrics sampleMetricsFromDistances(const torch::Tensor& samplesToReferences,
                                         const torch::Tensor& samplesToSamples,
                                         const torch::Tensor& referencesToReferences) {
  if (samplesToReferences.dim() != 2 || samplesToReferences.size(0) < 1 || samplesToReferences.size(1) < 1) {
    throw std::invalid_argument("sampleMetrics: samples x references must be a non-empty matrix");
  }
  const int64_t s = samplesToReferences.size(0), r = samplesToReferences.size(1);
  requireSquare(samplesToSamples, s, "samples x samples");
  requireSquare(referencesToReferences, r, "references x references");
  const torch::Tensor sr = samplesToReferences.to(torch::kFloat64);
  SampleMetrics metrics;
  metrics.minimumMatchingDistance = std::get<0>(sr.min(0)).mean().item<double>();
  const torch::Tensor nearestReference = std::get<1>(sr.min(1));
  metrics.coverage =
      static_cast<double>(std::get<0>(at::_unique(nearestReference)).numel()) / static_cast<double>(r);

  // Pooled leave-one-out 1-NN: samples are 0..s-1, references s..s+r-1.
  const double infinity = std::numeric_limits<double>::infinity();
  const torch::Tensor ss = samplesToSamples.to(torch::kFloat64).clone().fill_diagonal_(infinity);
  const torch::Tensor rr = referencesToReferences.to(torch::kFloat64).clone().fill_diagonal_(infinity);
  const torch::Tensor pooled = torch::cat({torch::cat({ss, sr}, 1), torch::cat({sr.t(), rr}, 1)}, 0);
  const torch::Tensor nearest = std::get<1>(pooled.min(1));
  const torch::Tensor isSample = torch::arange(s + r) < s;
  const torch::Tensor nearestIsSample = nearest < s;
  metrics.nearestNeighbourAccuracy = (isSample == nearestIsSample).to(torch::kFloat64).mean().item<double>();
  return metrics;
}

SampleMetrics sampleMetrics(const torch::Tensor& samples, const torch::Tensor& references) {
  return sampleMetricsFromDistances(meshDistances(samples, references), meshDistances(samples, samples),
                                    meshDistances(references, references));
}

}  // namespace n3dmm
