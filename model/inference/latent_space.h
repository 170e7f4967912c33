#pragma once
// The latent space as the explorer moves through it: the training codes' Gaussian in two slider bases
// (per axis, and along its principal directions), sampling, interpolation, analogies and the text form of
// a code that users copy and paste.
#include <string>
#include <vector>

#include "model/core/random.h"
#include "model/format/checkpoint.h"

namespace n3dmm {

// The training codes' Gaussian, in the two slider bases the explorer offers.
struct LatentGaussian {
  std::vector<float> mean;                 // d
  std::vector<float> covariance;           // d*d row-major
  std::vector<float> axisStd;              // d: sqrt(diag), floored at a tiny positive value
  std::vector<float> principalDirections;  // d*d: row k is the k-th unit eigenvector, variance descending
  std::vector<float> principalStd;         // d: sqrt(eigenvalue), descending, floored

  // Validates (square, symmetric within tolerance, finite) and eigen-decomposes; throws naming the problem.
  static LatentGaussian fromStatistics(const LatentStatistics& statistics);

  // The latent size d.
  int size() const;
  // mean + s_i * axisStd_i.
  std::vector<float> codeFromAxisSigmas(const std::vector<float>& sigmas) const;
  // (code_i - mean_i) / axisStd_i.
  std::vector<float> axisSigmasFromCode(const std::vector<float>& code) const;
  // mean + sum_k s_k std_k dir_k.
  std::vector<float> codeFromPrincipalSigmas(const std::vector<float>& sigmas) const;
  // dir_k . (code - mean) / std_k.
  std::vector<float> principalSigmasFromCode(const std::vector<float>& code) const;
  // mean + L n with L the Cholesky factor (covariance jittered if needed) and n ~ N(0, truncation^2 I).
  std::vector<float> sample(Random& random, float truncation = 1.0f) const;

  // The lower Cholesky factor, d*d row-major; computed once by fromStatistics.
  std::vector<float> choleskyFactor;
};

// a + alpha (b - a); alpha outside [0, 1] extrapolates. Throws when the sizes differ.
std::vector<float> interpolateCodes(const std::vector<float>& a, const std::vector<float>& b, float alpha);
// A:B::C:D, D = C + B - A. Throws when the sizes differ.
std::vector<float> analogyCode(const std::vector<float>& a, const std::vector<float>& b,
                               const std::vector<float>& c);
// "0.1234, -1.5, ..." with enough digits to round-trip every float exactly.
std::string formatCode(const std::vector<float>& code);
// Parses "z1, z2 ..." (commas and/or whitespace, optional surrounding [ ]); throws
// "latent code: expected 16 values, found 15" or naming the bad token and its position.
std::vector<float> parseCode(const std::string& text, int expectedSize);

}  // namespace n3dmm
