#include "model/inference/latent_space.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace n3dmm {
namespace {

// A full-rank covariance with correlated axes of very different scales: B B^T + small diagonal.
LatentStatistics correlatedStatistics(int d, uint64_t seed) {
  Random random(seed);
  torch::Tensor b = torch::empty({d, d}, torch::kFloat64);
  torch::Tensor mean = torch::empty({d}, torch::kFloat64);
  for (int i = 0; i < d; ++i) {
    mean[i] = random.normal();
    for (int j = 0; j < d; ++j) b[i][j] = random.normal() * (1.0 + i);
  }
  LatentStatistics statistics;
  statistics.mean = mean.to(torch::kFloat);
  statistics.covariance = torch::matmul(b, b.t()) + 0.1 * torch::eye(d, torch::kFloat64);
  return statistics;
}

std::vector<float> randomVector(Random& random, int d, double scale = 1.0) {
  std::vector<float> values(static_cast<size_t>(d));
  for (float& value : values) value = static_cast<float>(scale * random.normal());
  return values;
}

double maxAbsDifference(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  double largest = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    largest = std::max(largest, std::abs(static_cast<double>(a[i]) - b[i]));
  return largest;
}

std::string errorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

TEST(LatentGaussian, HoldsTheStatisticsAndAnOrthonormalDescendingEigenbasis) {
  const int d = 7;
  const LatentStatistics statistics = correlatedStatistics(d, 3);
  const LatentGaussian gaussian = LatentGaussian::fromStatistics(statistics);
  ASSERT_EQ(gaussian.size(), d);
  ASSERT_EQ(gaussian.covariance.size(), static_cast<size_t>(d * d));
  ASSERT_EQ(gaussian.principalDirections.size(), static_cast<size_t>(d * d));
  const auto c = statistics.covariance.accessor<double, 2>();
  for (int i = 0; i < d; ++i) {
    EXPECT_EQ(gaussian.mean[i], statistics.mean[i].item<float>());
    EXPECT_NEAR(gaussian.axisStd[i], std::sqrt(c[i][i]), 1e-5 * std::sqrt(c[i][i]));
  }
  for (int k = 0; k + 1 < d; ++k) EXPECT_GT(gaussian.principalStd[k], gaussian.principalStd[k + 1]);
  // Rows orthonormal, and sum_k std_k^2 dir_k dir_k^T rebuilds the covariance.
  for (int k = 0; k < d; ++k) {
    for (int m = 0; m < d; ++m) {
      double product = 0;
      for (int i = 0; i < d; ++i)
        product += static_cast<double>(gaussian.principalDirections[k * d + i]) *
                   gaussian.principalDirections[m * d + i];
      EXPECT_NEAR(product, k == m ? 1.0 : 0.0, 1e-6) << k << ", " << m;
    }
  }
  const double scale = gaussian.principalStd[0] * gaussian.principalStd[0];
  for (int i = 0; i < d; ++i) {
    for (int j = 0; j < d; ++j) {
      double rebuilt = 0;
      for (int k = 0; k < d; ++k) {
        rebuilt += static_cast<double>(gaussian.principalStd[k]) * gaussian.principalStd[k] *
                   gaussian.principalDirections[k * d + i] * gaussian.principalDirections[k * d + j];
      }
      EXPECT_NEAR(rebuilt, c[i][j], 1e-5 * scale);
    }
  }
  // Each direction's largest component is positive: slider directions do not flip between runs.
  for (int k = 0; k < d; ++k) {
    float largest = 0;
    for (int i = 0; i < d; ++i) {
      const float value = gaussian.principalDirections[k * d + i];
      if (std::abs(value) > std::abs(largest)) largest = value;
    }
    EXPECT_GT(largest, 0) << "direction " << k;
  }
}

TEST(LatentGaussian, SigmasAndCodesRoundTripInBothBases) {
  const int d = 16;
  const LatentGaussian gaussian = LatentGaussian::fromStatistics(correlatedStatistics(d, 11));
  Random random(5);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<float> sigmas = randomVector(random, d, 2.0);
    EXPECT_LT(maxAbsDifference(gaussian.axisSigmasFromCode(gaussian.codeFromAxisSigmas(sigmas)), sigmas),
              1e-4);
    EXPECT_LT(
        maxAbsDifference(gaussian.principalSigmasFromCode(gaussian.codeFromPrincipalSigmas(sigmas)), sigmas),
        1e-4);
    const std::vector<float> code = randomVector(random, d, 5.0);
    EXPECT_LT(maxAbsDifference(gaussian.codeFromAxisSigmas(gaussian.axisSigmasFromCode(code)), code), 1e-4);
    EXPECT_LT(
        maxAbsDifference(gaussian.codeFromPrincipalSigmas(gaussian.principalSigmasFromCode(code)), code),
        1e-3);
  }
  // Zero sigmas are the mean; one sigma moves along exactly one axis or principal direction.
  const std::vector<float> zero(d, 0.0f);
  EXPECT_EQ(gaussian.codeFromAxisSigmas(zero), gaussian.mean);
  EXPECT_LT(maxAbsDifference(gaussian.codeFromPrincipalSigmas(zero), gaussian.mean), 1e-7);
  std::vector<float> unit = zero;
  unit[3] = 1.0f;
  std::vector<float> expected = gaussian.mean;
  expected[3] += gaussian.axisStd[3];
  EXPECT_EQ(gaussian.codeFromAxisSigmas(unit), expected);
  const std::vector<float> along = gaussian.codeFromPrincipalSigmas(unit);
  for (int i = 0; i < d; ++i) {
    EXPECT_NEAR(along[i] - gaussian.mean[i],
                gaussian.principalStd[3] * gaussian.principalDirections[3 * d + i],
                1e-5 * gaussian.principalStd[0]);
  }
  EXPECT_THROW(gaussian.codeFromAxisSigmas(std::vector<float>(d - 1)), std::runtime_error);
  EXPECT_THROW(gaussian.principalSigmasFromCode(std::vector<float>(d + 1)), std::runtime_error);
}

TEST(LatentGaussian, SamplesFollowTheStatisticsAndTruncationScalesThem) {
  const int d = 6;
  const LatentStatistics statistics = correlatedStatistics(d, 21);
  const LatentGaussian gaussian = LatentGaussian::fromStatistics(statistics);
  const int count = 20000;
  for (float truncation : {1.0f, 0.5f}) {
    SCOPED_TRACE("truncation " + std::to_string(truncation));
    Random random(8);
    torch::Tensor samples = torch::empty({count, d}, torch::kFloat64);
    for (int s = 0; s < count; ++s) {
      const std::vector<float> code = gaussian.sample(random, truncation);
      for (int i = 0; i < d; ++i) samples[s][i] = code[i];
    }
    const torch::Tensor mean = samples.mean(0);
    const torch::Tensor centred = samples - mean;
    const torch::Tensor covariance = torch::matmul(centred.t(), centred) / (count - 1);
    const torch::Tensor expected = statistics.covariance * (truncation * truncation);
    const auto c = expected.accessor<double, 2>();
    for (int i = 0; i < d; ++i) {
      // Four standard errors of the mean; about 2 % of sqrt(c_ii c_jj) for the covariance at this count.
      EXPECT_NEAR(mean[i].item<double>(), gaussian.mean[i], 4 * std::sqrt(c[i][i] / count));
      for (int j = 0; j < d; ++j) {
        EXPECT_NEAR(covariance[i][j].item<double>(), c[i][j], 0.04 * std::sqrt(c[i][i] * c[j][j]))
            << i << ", " << j;
      }
    }
  }
  Random first(3), second(3);
  EXPECT_EQ(gaussian.sample(first), gaussian.sample(second));
  EXPECT_EQ(gaussian.sample(first, 0.0f), gaussian.mean);
  EXPECT_THROW(gaussian.sample(first, -1.0f), std::runtime_error);
  EXPECT_THROW(gaussian.sample(first, std::numeric_limits<float>::quiet_NaN()), std::runtime_error);
}

TEST(LatentGaussian, SingularCovarianceIsFlooredAndStillSamples) {
  // Codes on a line: rank one, as with fewer training meshes than latent dimensions.
  const int d = 4;
  const torch::Tensor line = torch::tensor({1.0, 2.0, -1.0, 0.5}, torch::kFloat64);
  LatentStatistics statistics;
  statistics.mean = torch::zeros({d});
  statistics.covariance = torch::outer(line, line);
  statistics.covariance[3][3] = 0.0;  // and one axis without any variance
  statistics.covariance[0][3] = statistics.covariance[3][0] = 0.0;
  statistics.covariance[1][3] = statistics.covariance[3][1] = 0.0;
  statistics.covariance[2][3] = statistics.covariance[3][2] = 0.0;
  const LatentGaussian gaussian = LatentGaussian::fromStatistics(statistics);
  for (float value : gaussian.axisStd) EXPECT_GT(value, 0);
  for (float value : gaussian.principalStd) EXPECT_GT(value, 0);
  EXPECT_NEAR(gaussian.principalStd[0], std::sqrt(1.0 + 4.0 + 1.0), 1e-5);
  EXPECT_LT(gaussian.principalStd[1], 1e-4);
  // Sigmas of any code stay finite, and samples keep to the line.
  for (float sigma : gaussian.principalSigmasFromCode({1, 1, 1, 1})) EXPECT_TRUE(std::isfinite(sigma));
  Random random(2);
  for (int s = 0; s < 100; ++s) {
    const std::vector<float> code = gaussian.sample(random);
    const double t = code[0];
    EXPECT_NEAR(code[1], 2 * t, 1e-3 * (1 + std::abs(t)));
    EXPECT_NEAR(code[2], -t, 1e-3 * (1 + std::abs(t)));
    EXPECT_NEAR(code[3], 0.0, 1e-3);
  }
  // All zero: the floors keep every sigma finite.
  statistics.covariance = torch::zeros({d, d});
  const LatentGaussian flat = LatentGaussian::fromStatistics(statistics);
  EXPECT_LT(maxAbsDifference(flat.sample(random), flat.mean), 1e-9);
  for (float sigma : flat.axisSigmasFromCode({1, 1, 1, 1})) EXPECT_TRUE(std::isfinite(sigma));
}

TEST(LatentGaussian, MalformedStatisticsAreRefusedByName) {
  const LatentStatistics good = correlatedStatistics(3, 1);
  const auto errorFor = [&](const std::function<void(LatentStatistics&)>& edit) {
    LatentStatistics statistics{good.mean.clone(), good.covariance.clone()};
    edit(statistics);
    return errorOf([&] { LatentGaussian::fromStatistics(statistics); });
  };
  EXPECT_EQ(errorFor([](LatentStatistics&) {}), "");
  EXPECT_EQ(errorFor([](LatentStatistics& s) { s.covariance = torch::eye(4); }),
            "latent statistics: covariance: expected shape (3, 3), found (4, 4)");
  EXPECT_EQ(errorFor([](LatentStatistics& s) { s.covariance = torch::ones({3}); }),
            "latent statistics: covariance: expected shape (3, 3), found (3)");
  EXPECT_EQ(errorFor([](LatentStatistics& s) { s.mean = torch::Tensor(); }),
            "latent statistics: mean: missing");
  EXPECT_EQ(errorFor([](LatentStatistics& s) { s.mean = torch::zeros({0}); }),
            "latent statistics: mean: expected shape (d) with d >= 1, found (0)");
  EXPECT_EQ(errorFor([](LatentStatistics& s) { s.mean[1] = std::numeric_limits<float>::infinity(); }),
            "latent statistics: mean: not every value is finite");
  EXPECT_EQ(errorFor([](LatentStatistics& s) { s.covariance[2][2] = std::nan(""); }),
            "latent statistics: covariance: not every value is finite");
  EXPECT_EQ(errorFor([](LatentStatistics& s) {
              s.covariance[0][2] += 1.0;
            }).rfind("latent statistics: covariance: not symmetric: (0, 2) is", 0),
            0u);
  EXPECT_EQ(errorFor([](LatentStatistics& s) { s.covariance = -torch::eye(3); }),
            "latent statistics: covariance: variance 0 is -1.000000, expected >= 0");
  EXPECT_EQ(errorFor([](LatentStatistics& s) {
              s.covariance = torch::tensor({{1.0, 2.0, 0.0}, {2.0, 1.0, 0.0}, {0.0, 0.0, 1.0}});
            }).rfind("latent statistics: covariance: not positive semi-definite: eigenvalue -1.0", 0),
            0u);
}

TEST(LatentCodes, InterpolationAndAnalogyValues) {
  const std::vector<float> a{0, 1, -2}, b{2, 1, 2}, c{10, 20, 30};
  EXPECT_EQ(interpolateCodes(a, b, 0.0f), a);
  EXPECT_EQ(interpolateCodes(a, b, 1.0f), b);
  EXPECT_EQ(interpolateCodes(a, b, 0.25f), (std::vector<float>{0.5f, 1, -1}));
  EXPECT_EQ(interpolateCodes(a, b, 1.5f), (std::vector<float>{3, 1, 4}));
  EXPECT_EQ(interpolateCodes(a, b, -1.0f), (std::vector<float>{-2, 1, -6}));
  EXPECT_EQ(analogyCode(a, b, c), (std::vector<float>{12, 20, 34}));
  EXPECT_EQ(analogyCode(a, a, c), c);
  EXPECT_EQ(errorOf([&] { interpolateCodes(a, {1, 2}, 0.5f); }), "interpolateCodes: codes of 3 and 2 values");
  EXPECT_EQ(errorOf([&] { analogyCode(a, b, {1}); }), "analogyCode: codes of 3 and 1 values");
}

TEST(LatentCodes, FormatAndParseRoundTripEveryFloatBitForBit) {
  Random random(4);
  std::vector<float> code;
  for (int i = 0; i < 200; ++i)
    code.push_back(static_cast<float>(random.normal() * std::pow(10.0, random.uniform(-30, 30))));
  code.insert(code.end(), {0.0f, -0.0f, 0.1f, 1.0f / 3.0f, std::numeric_limits<float>::max(),
                           std::numeric_limits<float>::lowest(), std::numeric_limits<float>::denorm_min(),
                           std::numeric_limits<float>::min()});
  const std::string text = formatCode(code);
  const std::vector<float> parsed = parseCode(text, static_cast<int>(code.size()));
  ASSERT_EQ(parsed.size(), code.size());
  EXPECT_EQ(std::memcmp(parsed.data(), code.data(), code.size() * sizeof(float)), 0);
  EXPECT_EQ(formatCode({0.1234f, -1.5f, 2.0f}), "0.1234, -1.5, 2");
  EXPECT_EQ(formatCode({}), "");
}

TEST(LatentCodes, ParseAcceptsCommonSpellings) {
  const std::vector<float> expected{0.5f, -1.0f, 2.0f, 1e-3f};
  for (const char* text : {"0.5, -1, 2, 1e-3", "0.5 -1 2 0.001", "[0.5, -1, 2, 1e-3]",
                                  "  [ 0.5 -1\n 2\t+1E-3 ] \n", "0.5,-1,2,0.001", "0.5 ,\n-1 , 2 ,1e-3"}) {
    EXPECT_EQ(parseCode(text, 4), expected) << text;
  }
  EXPECT_EQ(parseCode("[]", 0), std::vector<float>{});
}

TEST(LatentCodes, ParseErrorsNameTheCountOrTheBadToken) {
  const std::string fifteen = formatCode(std::vector<float>(15, 0.25f));
  EXPECT_EQ(errorOf([&] { parseCode(fifteen, 16); }), "latent code: expected 16 values, found 15");
  EXPECT_EQ(errorOf([&] { parseCode("", 16); }), "latent code: expected 16 values, found 0");
  EXPECT_EQ(errorOf([&] { parseCode("1, 2, abc, 4", 4); }),
            "latent code: value 3 'abc' at character 7 is not a number");
  EXPECT_EQ(errorOf([&] { parseCode("1, 2.5x", 2); }),
            "latent code: value 2 '2.5x' at character 4 is not a number");
  EXPECT_EQ(errorOf([&] { parseCode("1, 1e50", 2); }),
            "latent code: value 2 '1e50' at character 4 is out of the range of a float");
  EXPECT_EQ(errorOf([&] { parseCode("nan 1", 2); }),
            "latent code: value 1 'nan' at character 1 is not finite");
  EXPECT_EQ(errorOf([&] { parseCode("1,,2", 2); }),
            "latent code: value 2 is empty: a comma too many at character 3");
  EXPECT_EQ(errorOf([&] { parseCode(", 1", 1); }),
            "latent code: value 1 is empty: a comma too many at character 1");
  EXPECT_EQ(errorOf([&] { parseCode("1, 2,", 2); }),
            "latent code: value 3 is empty: a comma too many at character 5");
  EXPECT_EQ(errorOf([&] { parseCode("[1, 2", 2); }), "latent code: unmatched '['");
  EXPECT_EQ(errorOf([&] { parseCode("1, 2]", 2); }), "latent code: unmatched ']'");
}

}  // namespace
}  // namespace n3dmm
