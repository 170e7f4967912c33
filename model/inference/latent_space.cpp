#include "model/inference/latent_space.h"

#include <torch/torch.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace n3dmm {
namespace {

constexpr char kSource[] = "latent statistics";

// Relative tolerances against the largest variance: float32 storage of a covariance computed in double
// leaves asymmetries and negative eigenvalues of about 1e-7 of it, a wrong matrix far more.
constexpr double kSymmetryTolerance = 1e-5;
constexpr double kDefinitenessTolerance = 1e-5;
// Standard deviations below this share of the largest are floored, so that sigmas stay finite.
constexpr double kRelativeStdFloor = 1e-6;
constexpr double kAbsoluteStdFloor = 1e-12;

[[noreturn]] void fail(const std::string& field, const std::string& message) {
  throw std::runtime_error(std::string(kSource) + ": " + field + ": " + message);
}

void checkSize(const char* function, const std::vector<float>& values, int expected, const char* what) {
  if (values.size() != static_cast<size_t>(expected)) {
    throw std::runtime_error(std::string(function) + ": expected " + std::to_string(expected) + " " + what +
                             ", found " + std::to_string(values.size()));
  }
}

void checkSameSize(const char* function, const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) {
    throw std::runtime_error(std::string(function) + ": codes of " + std::to_string(a.size()) + " and " +
                             std::to_string(b.size()) + " values");
  }
}

// "(4, 4)", as the checkpoint's messages write shapes.
std::string shapeOf(const torch::Tensor& tensor) {
  std::string text;
  for (int64_t extent : tensor.sizes()) text += (text.empty() ? "" : ", ") + std::to_string(extent);
  return "(" + text + ")";
}

std::vector<float> toFloats(const torch::Tensor& tensor) {
  const torch::Tensor contiguous = tensor.to(torch::kFloat).contiguous();
  const float* data = contiguous.data_ptr<float>();
  return std::vector<float>(data, data + contiguous.numel());
}

// The Cholesky factor of a positive semi-definite matrix; a jitter on the diagonal, grown until the
// factorisation succeeds, makes singular covariances (fewer codes than dimensions) usable.
torch::Tensor choleskyWithJitter(const torch::Tensor& covariance, double scale) {
  const int64_t d = covariance.size(0);
  const torch::Tensor identity = torch::eye(d, torch::kFloat64);
  double jitter = 0;
  for (int attempt = 0; attempt < 12; ++attempt) {
    const auto [factor, info] = torch::linalg_cholesky_ex(covariance + jitter * identity);
    if (info.item<int64_t>() == 0 && torch::isfinite(factor).all().item<bool>()) return factor;
    jitter = jitter == 0 ? 1e-12 * scale : jitter * 10;
  }
  fail("covariance",
       "no Cholesky factor even with a jitter of " + std::to_string(jitter) + " on the diagonal");
}

}  // namespace

LatentGaussian LatentGaussian::fromStatistics(const LatentStatistics& statistics) {
  if (!statistics.mean.defined()) fail("mean", "missing");
  if (!statistics.covariance.defined()) fail("covariance", "missing");
  const torch::Tensor mean = statistics.mean.detach().to(torch::kCPU, torch::kFloat64).contiguous();
  const torch::Tensor covariance =
      statistics.covariance.detach().to(torch::kCPU, torch::kFloat64).contiguous();
  if (mean.dim() != 1 || mean.size(0) < 1)
    fail("mean", "expected shape (d) with d >= 1, found " + shapeOf(mean));
  const int64_t d = mean.size(0);
  if (covariance.dim() != 2 || covariance.size(0) != d || covariance.size(1) != d) {
    fail("covariance", "expected shape (" + std::to_string(d) + ", " + std::to_string(d) + "), found " +
                           shapeOf(covariance));
  }
  if (!torch::isfinite(mean).all().item<bool>()) fail("mean", "not every value is finite");
  if (!torch::isfinite(covariance).all().item<bool>()) fail("covariance", "not every value is finite");

  const auto c = covariance.accessor<double, 2>();
  double largestVariance = 0;
  for (int64_t i = 0; i < d; ++i) largestVariance = std::max(largestVariance, c[i][i]);
  const double tolerance = kSymmetryTolerance * std::max(largestVariance, kAbsoluteStdFloor);
  for (int64_t i = 0; i < d; ++i) {
    if (c[i][i] < -tolerance) {
      fail("covariance",
           "variance " + std::to_string(i) + " is " + std::to_string(c[i][i]) + ", expected >= 0");
    }
    for (int64_t j = i + 1; j < d; ++j) {
      if (std::abs(c[i][j] - c[j][i]) > tolerance) {
        fail("covariance", "not symmetric: (" + std::to_string(i) + ", " + std::to_string(j) + ") is " +
                               std::to_string(c[i][j]) + " but (" + std::to_string(j) + ", " +
                               std::to_string(i) + ") is " + std::to_string(c[j][i]));
      }
    }
  }
  const torch::Tensor symmetric = 0.5 * (covariance + covariance.t());

  // eigh gives ascending eigenvalues with eigenvectors in the columns.
  const auto [eigenvalues, eigenvectors] = torch::linalg_eigh(symmetric);
  const torch::Tensor values = eigenvalues.flip(0);
  torch::Tensor directions = eigenvectors.flip(1).t().contiguous();
  const double largestEigenvalue = values[0].item<double>();
  const double smallestEigenvalue = values[d - 1].item<double>();
  if (smallestEigenvalue < -kDefinitenessTolerance * std::max(largestEigenvalue, kAbsoluteStdFloor)) {
    fail("covariance", "not positive semi-definite: eigenvalue " + std::to_string(smallestEigenvalue) +
                           " against a largest of " + std::to_string(largestEigenvalue));
  }
  // Eigenvectors have no inherent sign: make each one's largest component positive so that a slider's
  // direction does not flip between runs or platforms.
  const torch::Tensor largest = directions.abs().argmax(1);
  const torch::Tensor signs = torch::where(directions.gather(1, largest.unsqueeze(1)) < 0, -1.0, 1.0);
  directions = directions * signs;

  const double floor = std::max(kRelativeStdFloor * std::sqrt(std::max(largestVariance, largestEigenvalue)),
                                kAbsoluteStdFloor);
  LatentGaussian gaussian;
  gaussian.mean = toFloats(mean);
  gaussian.covariance = toFloats(symmetric);
  gaussian.axisStd = toFloats(symmetric.diagonal().clamp_min(0).sqrt().clamp_min(floor));
  gaussian.principalDirections = toFloats(directions);
  gaussian.principalStd = toFloats(values.clamp_min(0).sqrt().clamp_min(floor));
  gaussian.choleskyFactor = toFloats(choleskyWithJitter(symmetric, std::max(largestVariance, floor * floor)));
  return gaussian;
}

int LatentGaussian::size() const {
  return static_cast<int>(mean.size());
}

std::vector<float> LatentGaussian::codeFromAxisSigmas(const std::vector<float>& sigmas) const {
  checkSize("codeFromAxisSigmas", sigmas, size(), "sigmas");
  std::vector<float> code(mean.size());
  for (size_t i = 0; i < code.size(); ++i) code[i] = mean[i] + sigmas[i] * axisStd[i];
  return code;
}

std::vector<float> LatentGaussian::axisSigmasFromCode(const std::vector<float>& code) const {
  checkSize("axisSigmasFromCode", code, size(), "code values");
  std::vector<float> sigmas(mean.size());
  for (size_t i = 0; i < sigmas.size(); ++i) sigmas[i] = (code[i] - mean[i]) / axisStd[i];
  return sigmas;
}

std::vector<float> LatentGaussian::codeFromPrincipalSigmas(const std::vector<float>& sigmas) const {
  checkSize("codeFromPrincipalSigmas", sigmas, size(), "sigmas");
  const size_t d = mean.size();
  std::vector<double> code(mean.begin(), mean.end());
  for (size_t k = 0; k < d; ++k) {
    const double step = static_cast<double>(sigmas[k]) * principalStd[k];
    for (size_t i = 0; i < d; ++i) code[i] += step * principalDirections[k * d + i];
  }
  return std::vector<float>(code.begin(), code.end());
}

std::vector<float> LatentGaussian::principalSigmasFromCode(const std::vector<float>& code) const {
  checkSize("principalSigmasFromCode", code, size(), "code values");
  const size_t d = mean.size();
  std::vector<float> sigmas(d);
  for (size_t k = 0; k < d; ++k) {
    double projection = 0;
    for (size_t i = 0; i < d; ++i)
      projection += static_cast<double>(principalDirections[k * d + i]) * (code[i] - mean[i]);
    sigmas[k] = static_cast<float>(projection / principalStd[k]);
  }
  return sigmas;
}

std::vector<float> LatentGaussian::sample(Random& random, float truncation) const {
  if (!(truncation >= 0) || !std::isfinite(truncation))
    throw std::runtime_error("LatentGaussian::sample: truncation " + std::to_string(truncation) +
                             ", expected a finite value >= 0");
  const size_t d = mean.size();
  std::vector<double> noise(d);
  for (double& value : noise) value = truncation * random.normal();
  std::vector<float> code(d);
  for (size_t i = 0; i < d; ++i) {
    double value = mean[i];
    for (size_t j = 0; j <= i; ++j) value += static_cast<double>(choleskyFactor[i * d + j]) * noise[j];
    code[i] = static_cast<float>(value);
  }
  return code;
}

std::vector<float> interpolateCodes(const std::vector<float>& a, const std::vector<float>& b, float alpha) {
  checkSameSize("interpolateCodes", a, b);
  std::vector<float> code(a.size());
  for (size_t i = 0; i < code.size(); ++i) code[i] = a[i] + alpha * (b[i] - a[i]);
  return code;
}

std::vector<float> analogyCode(const std::vector<float>& a, const std::vector<float>& b,
                               const std::vector<float>& c) {
  checkSameSize("analogyCode", a, b);
  checkSameSize("analogyCode", a, c);
  std::vector<float> code(a.size());
  for (size_t i = 0; i < code.size(); ++i) code[i] = c[i] + (b[i] - a[i]);
  return code;
}

std::string formatCode(const std::vector<float>& code) {
  std::string text;
  char buffer[32];
  for (size_t i = 0; i < code.size(); ++i) {
    if (i > 0) text += ", ";
    // Without a precision, to_chars writes the shortest text that reads back as the same float.
    const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof buffer, code[i]);
    text.append(buffer, result.ptr);
  }
  return text;
}

std::vector<float> parseCode(const std::string& text, int expectedSize) {
  const std::string source = "latent code";
  size_t begin = 0, end = text.size();
  const auto isSpace = [](char ch) { return std::isspace(static_cast<unsigned char>(ch)) != 0; };
  while (begin < end && isSpace(text[begin])) ++begin;
  while (end > begin && isSpace(text[end - 1])) --end;
  const bool opens = begin < end && text[begin] == '[';
  const bool closes = end > begin && text[end - 1] == ']';
  if (opens != closes) throw std::runtime_error(source + ": unmatched '" + (opens ? "[" : "]") + "'");
  if (opens) {
    ++begin;
    --end;
  }

  std::vector<float> values;
  size_t position = begin;
  // Between two values: a run of whitespace with at most one comma; none before the first or after the last.
  for (;;) {
    const size_t allowed = values.empty() ? 0 : 1;
    size_t commas = 0, lastComma = 0;
    while (position < end && (isSpace(text[position]) || text[position] == ',')) {
      if (text[position] == ',') {
        lastComma = position;
        ++commas;
      }
      if (commas > allowed || (commas > 0 && position + 1 == end)) {
        throw std::runtime_error(source + ": value " + std::to_string(values.size() + 1) +
                                 " is empty: a comma too many at character " + std::to_string(lastComma + 1));
      }
      ++position;
    }
    if (position == end) break;
    size_t tokenEnd = position;
    while (tokenEnd < end && !isSpace(text[tokenEnd]) && text[tokenEnd] != ',') ++tokenEnd;
    const std::string token = text.substr(position, tokenEnd - position);
    const char* first = token.data();
    if (token.size() > 1 && token[0] == '+' && token[1] != '-') ++first;  // from_chars refuses '+'
    float value = 0;
    const std::from_chars_result result = std::from_chars(first, token.data() + token.size(), value);
    const std::string where = "value " + std::to_string(values.size() + 1) + " '" + token +
                              "' at character " + std::to_string(position + 1);
    if (result.ec == std::errc::result_out_of_range)
      throw std::runtime_error(source + ": " + where + " is out of the range of a float");
    if (result.ec != std::errc() || result.ptr != token.data() + token.size())
      throw std::runtime_error(source + ": " + where + " is not a number");
    if (!std::isfinite(value)) throw std::runtime_error(source + ": " + where + " is not finite");
    values.push_back(value);
    position = tokenEnd;
  }
  if (values.size() != static_cast<size_t>(std::max(expectedSize, 0))) {
    throw std::runtime_error(source + ": expected " + std::to_string(expectedSize) + " values, found " +
                             std::to_string(values.size()));
  }
  return values;
}

}  // namespace n3dmm
