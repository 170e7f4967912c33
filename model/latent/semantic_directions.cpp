#include "model/latent/semantic_directions.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_set>

namespace n3dmm {
namespace {

constexpr char kSource[] = "semantic directions";
// Ridge on the standardised attributes (unit variance each): shrinks coefficients by about 0.1 %, and keeps
// nearly collinear attributes from trading huge coefficients of opposite sign.
constexpr double kRidge = 1e-3;

[[noreturn]] void fail(const std::string& message) {
  throw std::runtime_error(std::string(kSource) + ": " + message);
}

// Solves G X = R in place of R for a symmetric positive definite G [k, k] and R [k, d], by Cholesky.
void solveSymmetricPositive(std::vector<double> g, size_t k, std::vector<double>& r, size_t d) {
  for (size_t j = 0; j < k; ++j) {
    double pivot = g[j * k + j];
    for (size_t m = 0; m < j; ++m) pivot -= g[j * k + m] * g[j * k + m];
    // The ridge keeps every pivot above kRidge in exact arithmetic; this guards against rounding only.
    pivot = std::sqrt(std::max(pivot, kRidge * 1e-6));
    g[j * k + j] = pivot;
    for (size_t i = j + 1; i < k; ++i) {
      double value = g[i * k + j];
      for (size_t m = 0; m < j; ++m) value -= g[i * k + m] * g[j * k + m];
      g[i * k + j] = value / pivot;
    }
  }
  for (size_t column = 0; column < d; ++column) {
    for (size_t i = 0; i < k; ++i) {  // L y = r
      double value = r[i * d + column];
      for (size_t m = 0; m < i; ++m) value -= g[i * k + m] * r[m * d + column];
      r[i * d + column] = value / g[i * k + i];
    }
    for (size_t i = k; i-- > 0;) {  // L^T x = y
      double value = r[i * d + column];
      for (size_t m = i + 1; m < k; ++m) value -= g[m * k + i] * r[m * d + column];
      r[i * d + column] = value / g[i * k + i];
    }
  }
}

// Attribute names key the sliders: each must be present and unique.
void checkNames(const std::vector<std::string>& names) {
  std::unordered_set<std::string> seen;
  for (size_t j = 0; j < names.size(); ++j) {
    if (names[j].empty()) fail("attribute " + std::to_string(j) + " has an empty name");
    if (!seen.insert(names[j]).second) fail("attribute name '" + names[j] + "' appears twice");
  }
}

// The mean code; checks every code value before any attribute is looked at.
std::vector<double> meanCode(const float* codes, size_t count, size_t d) {
  const auto n = static_cast<double>(count);
  std::vector<double> codeMean(d, 0.0);
  for (size_t s = 0; s < count; ++s) {
    for (size_t i = 0; i < d; ++i) {
      const float value = codes[s * d + i];
      if (!std::isfinite(value))
        fail("code " + std::to_string(s) + ", value " + std::to_string(i) + " is not finite");
      codeMean[i] += value;
    }
  }
  for (double& value : codeMean) value /= n;
  return codeMean;
}

// What is fitted: codes [count, d] and attributes [count, attributeCount], row-major, and the mean code.
struct Samples {
  const float* codes;
  const float* attributes;
  size_t count, d, attributeCount;
  std::vector<double> codeMean;

  double n() const { return static_cast<double>(count); }
  float attribute(size_t s, size_t column) const { return attributes[s * attributeCount + column]; }
  double centredCode(size_t s, size_t i) const { return codes[s * d + i] - codeMean[i]; }
};

// The attributes that vary, in the order of names; the constant ones carry no direction.
struct VaryingAttributes {
  std::vector<SemanticDirection> directions;
  std::vector<size_t> columns;  // each one's column in the attributes
  std::vector<double> mean, deviation;
};

// Statistics per attribute (checking every value), and a direction with its range for each that varies.
VaryingAttributes varyingAttributes(const Samples& samples, const std::vector<std::string>& names) {
  const double n = samples.n();
  VaryingAttributes varying;
  for (size_t j = 0; j < samples.attributeCount; ++j) {
    double sum = 0, low = samples.attributes[j], high = samples.attributes[j];
    for (size_t s = 0; s < samples.count; ++s) {
      const float value = samples.attribute(s, j);
      if (!std::isfinite(value))
        fail("attribute '" + names[j] + "' of code " + std::to_string(s) + " is not finite");
      sum += value;
      low = std::min<double>(low, value);
      high = std::max<double>(high, value);
    }
    if (low == high) continue;
    const double mean = sum / n;
    double squares = 0;
    for (size_t s = 0; s < samples.count; ++s) {
      const double centred = samples.attribute(s, j) - mean;
      squares += centred * centred;
    }
    SemanticDirection direction;
    direction.name = names[j];
    direction.mean = static_cast<float>(mean);
    direction.low = static_cast<float>(low);
    direction.high = static_cast<float>(high);
    direction.readout.assign(samples.d, 0.0f);  // until the codes are known to determine anything
    direction.readoutIntercept = direction.mean;
    varying.directions.push_back(std::move(direction));
    varying.columns.push_back(j);
    varying.mean.push_back(mean);
    varying.deviation.push_back(std::sqrt(squares / n));
  }
  return varying;
}

// Normal equations on standardised attributes and centred codes: (A'A / n + ridge I) B = A'Z / n.
void fitDirections(const Samples& samples, VaryingAttributes& varying) {
  const size_t k = varying.columns.size(), d = samples.d;
  const double n = samples.n();
  std::vector<double> standardised(k), centred(d);
  std::vector<double> gram(k * k, 0.0), rightHand(k * d, 0.0);
  for (size_t s = 0; s < samples.count; ++s) {
    for (size_t a = 0; a < k; ++a)
      standardised[a] = (samples.attribute(s, varying.columns[a]) - varying.mean[a]) / varying.deviation[a];
    for (size_t i = 0; i < d; ++i) centred[i] = samples.centredCode(s, i);
    for (size_t a = 0; a < k; ++a) {
      for (size_t b = 0; b <= a; ++b) gram[a * k + b] += standardised[a] * standardised[b];
      for (size_t i = 0; i < d; ++i) rightHand[a * d + i] += standardised[a] * centred[i];
    }
  }
  for (size_t a = 0; a < k; ++a) {
    for (size_t b = 0; b <= a; ++b) {
      gram[a * k + b] /= n;
      gram[b * k + a] = gram[a * k + b];
    }
    gram[a * k + a] += kRidge;
    for (size_t i = 0; i < d; ++i) rightHand[a * d + i] /= n;
  }
  solveSymmetricPositive(std::move(gram), k, rightHand, d);

  for (size_t a = 0; a < k; ++a) {
    SemanticDirection& direction = varying.directions[a];
    // Coefficients per standard deviation of the attribute, turned into per unit of it.
    direction.direction.resize(d);
    for (size_t i = 0; i < d; ++i)
      direction.direction[i] = static_cast<float>(rightHand[a * d + i] / varying.deviation[a]);
  }
}

// Quality: how much of each attribute the codes determine, the r2 of its least-squares prediction from
// the centred codes: (Z'Z / n) w = Z'a / n, r2 = (w . Z'a / n) / var(a). A tiny relative ridge keeps
// rank-deficient codes (fewer directions than dimensions) solvable.
void fitReadouts(const Samples& samples, VaryingAttributes& varying) {
  const size_t k = varying.columns.size(), d = samples.d;
  const double n = samples.n();
  std::vector<double> centred(d);
  std::vector<double> codeGram(d * d, 0.0), codeCross(d * k, 0.0);
  for (size_t s = 0; s < samples.count; ++s) {
    for (size_t i = 0; i < d; ++i) centred[i] = samples.centredCode(s, i);
    for (size_t i = 0; i < d; ++i) {
      for (size_t m = 0; m <= i; ++m) codeGram[i * d + m] += centred[i] * centred[m];
      for (size_t a = 0; a < k; ++a)
        codeCross[i * k + a] += centred[i] * (samples.attribute(s, varying.columns[a]) - varying.mean[a]);
    }
  }
  double trace = 0;
  for (size_t i = 0; i < d; ++i) {
    for (size_t m = 0; m <= i; ++m) {
      codeGram[i * d + m] /= n;
      codeGram[m * d + i] = codeGram[i * d + m];
    }
    trace += codeGram[i * d + i];
    for (size_t a = 0; a < k; ++a) codeCross[i * k + a] /= n;
  }
  if (!(trace > 0)) return;  // every code the same: the codes determine nothing
  for (size_t i = 0; i < d; ++i) codeGram[i * d + i] += 1e-9 * trace / static_cast<double>(d);
  std::vector<double> weights = codeCross;
  solveSymmetricPositive(codeGram, d, weights, k);
  for (size_t a = 0; a < k; ++a) {
    SemanticDirection& direction = varying.directions[a];
    double explained = 0, atMeanCode = 0;
    for (size_t i = 0; i < d; ++i) {
      explained += weights[i * k + a] * codeCross[i * k + a];
      atMeanCode += weights[i * k + a] * samples.codeMean[i];
      direction.readout[i] = static_cast<float>(weights[i * k + a]);
    }
    direction.readoutIntercept = static_cast<float>(varying.mean[a] - atMeanCode);
    const double r2 = explained / (varying.deviation[a] * varying.deviation[a]);
    direction.r2 = static_cast<float>(std::clamp(r2, 0.0, 1.0));
  }
}

}  // namespace

std::vector<SemanticDirection> fitSemanticDirections(const float* codes, size_t count, int latentSize,
                                                     const float* attributes,
                                                     const std::vector<std::string>& names) {
  if (count < 2) fail("expected at least 2 codes, found " + std::to_string(count));
  if (latentSize < 1) fail("latent size " + std::to_string(latentSize) + ", expected >= 1");
  checkNames(names);
  if (names.empty()) return {};
  const auto d = static_cast<size_t>(latentSize);
  const Samples samples{codes, attributes, count, d, names.size(), meanCode(codes, count, d)};
  VaryingAttributes varying = varyingAttributes(samples, names);
  if (varying.columns.empty()) return std::move(varying.directions);
  fitDirections(samples, varying);
  fitReadouts(samples, varying);
  return std::move(varying.directions);
}

namespace {

void checkSize(const char* operation, const std::vector<float>& values, const std::vector<float>& expected,
               const SemanticDirection& direction) {
  if (values.size() != expected.size()) {
    throw std::runtime_error(std::string(operation) + ": a code of " + std::to_string(values.size()) +
                             " values and direction '" + direction.name + "' of " +
                             std::to_string(expected.size()));
  }
}

double dot(const std::vector<float>& a, const std::vector<float>& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += static_cast<double>(a[i]) * b[i];
  return sum;
}

}  // namespace

float readAttribute(const std::vector<float>& code, const SemanticDirection& direction) {
  checkSize("readAttribute", code, direction.readout, direction);
  return direction.readoutIntercept + static_cast<float>(dot(code, direction.readout));
}

std::vector<float> withAttribute(const std::vector<float>& code, const SemanticDirection& direction,
                                 float value) {
  checkSize("withAttribute", code, direction.readout, direction);
  checkSize("withAttribute", code, direction.direction, direction);
  const double change = static_cast<double>(value) - readAttribute(code, direction);
  const double gain = dot(direction.readout, direction.direction);
  const bool alongDirection = gain >= kMinimumReadoutGain;
  const std::vector<float>& way = alongDirection ? direction.direction : direction.readout;
  const double wayGain = alongDirection ? gain : dot(direction.readout, direction.readout);
  std::vector<float> moved = code;
  if (!(wayGain > 0)) return moved;  // a readout of zero: no code reads anything else
  for (size_t i = 0; i < moved.size(); ++i) moved[i] += static_cast<float>(change / wayGain * way[i]);
  return moved;
}

void deriveReadout(SemanticDirection& direction, const std::vector<float>& meanCode) {
  checkSize("deriveReadout", meanCode, direction.direction, direction);
  const double norm = dot(direction.direction, direction.direction);
  direction.readout.assign(direction.direction.size(), 0.0f);
  if (norm > 0) {
    for (size_t i = 0; i < direction.readout.size(); ++i)
      direction.readout[i] = static_cast<float>(direction.direction[i] / norm);
  }
  direction.readoutIntercept = direction.mean - static_cast<float>(dot(meanCode, direction.readout));
}

}  // namespace n3dmm
