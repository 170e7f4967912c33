#include "model/io/latent_walk.h"

#include <cmath>
#include <stdexcept>

namespace n3dmm {
namespace {

void requireSteps(const char* function, int steps) {
  if (steps < 2) {
    throw std::runtime_error(std::string(function) + ": expected at least 2 steps, found " + std::to_string(steps));
  }
}

}  // namespace

std::vector<std::vector<float>> interpolationWalkCodes(const std::vector<float>& from, const std::vector<float>& to,
                                                       int steps) {
  requireSteps("latent walk", steps);
  std::vector<std::vector<float>> codes;
  codes.reserve(static_cast<size_t>(steps));
  for (int k = 0; k < steps; ++k) {
    // The end points are the given codes exactly, not a + 1 * (b - a) rounded.
    if (k == 0) {
      codes.push_back(interpolateCodes(from, to, 0.0f));
    } else if (k == steps - 1) {
      interpolateCodes(from, to, 1.0f);  // the size check
      codes.push_back(to);
    } else {
      codes.push_back(interpolateCodes(from, to, static_cast<float>(k) / static_cast<float>(steps - 1)));
    }
  }
  return codes;
}

std::vector<std::vector<float>> sweepWalkCodes(const LatentGaussian& gaussian, SweepBasis basis, int dimension,
                                               float lowSigma, float highSigma, int steps,
                                               const std::vector<float>& centre) {
  requireSteps("latent sweep", steps);
  const int d = gaussian.size();
  if (dimension < 0 || dimension >= d) {
    throw std::runtime_error("latent sweep: expected a dimension in [0, " + std::to_string(d) + "), found " +
                             std::to_string(dimension));
  }
  if (!std::isfinite(lowSigma) || !std::isfinite(highSigma) || lowSigma == highSigma) {
    throw std::runtime_error("latent sweep: expected two different finite bounds, found " +
                             std::to_string(lowSigma) + " and " + std::to_string(highSigma));
  }
  const std::vector<float>& start = centre.empty() ? gaussian.mean : centre;
  if (static_cast<int>(start.size()) != d) {
    throw std::runtime_error("latent sweep: expected a centre code of " + std::to_string(d) + " values, found " +
                             std::to_string(start.size()));
  }
  std::vector<float> sigmas =
      basis == SweepBasis::Axes ? gaussian.axisSigmasFromCode(start) : gaussian.principalSigmasFromCode(start);
  std::vector<std::vector<float>> codes;
  codes.reserve(static_cast<size_t>(steps));
  for (int k = 0; k < steps; ++k) {
    const float alpha = static_cast<float>(k) / static_cast<float>(steps - 1);
    sigmas[static_cast<size_t>(dimension)] = lowSigma + alpha * (highSigma - lowSigma);
    codes.push_back(basis == SweepBasis::Axes ? gaussian.codeFromAxisSigmas(sigmas)
                                              : gaussian.codeFromPrincipalSigmas(sigmas));
  }
  return codes;
}

MorphWalk decodeWalk(MorphableModel& model, const std::vector<std::vector<float>>& codes,
                     std::vector<std::string> frameNames) {
  const size_t latentSize = static_cast<size_t>(model.latentSize());
  std::vector<float> batch;
  batch.reserve(codes.size() * latentSize);
  for (size_t k = 0; k < codes.size(); ++k) {
    if (codes[k].size() != latentSize) {
      throw std::runtime_error("latent walk: code " + std::to_string(k) + ": expected " +
                               std::to_string(latentSize) + " values (the model's latent size), found " +
                               std::to_string(codes[k].size()));
    }
    batch.insert(batch.end(), codes[k].begin(), codes[k].end());
  }
  if (frameNames.empty()) {
    for (size_t k = 0; k < codes.size(); ++k) frameNames.push_back("frame " + std::to_string(k));
  }
  if (frameNames.size() != codes.size()) {
    throw std::runtime_error("latent walk: expected " + std::to_string(codes.size()) + " frame names, found " +
                             std::to_string(frameNames.size()));
  }
  const std::vector<float> decoded = codes.empty() ? std::vector<float>() : model.decode(batch.data(), codes.size());
  const size_t frameSize = model.vertexCount() * 3;
  MorphWalk walk;
  walk.triangles = model.checkpoint().templateMesh.triangles;
  walk.frameNames = std::move(frameNames);
  for (size_t k = 0; k < codes.size(); ++k) {
    walk.frames.emplace_back(decoded.begin() + static_cast<std::ptrdiff_t>(k * frameSize),
                             decoded.begin() + static_cast<std::ptrdiff_t>((k + 1) * frameSize));
  }
  return walk;
}

}  // namespace n3dmm
