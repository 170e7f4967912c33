#include "model/nn/matrix_product.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdint>
#include <limits>
#include <vector>

#include "model/nn/cpu_parallel.h"

namespace n3dmm {
namespace {

// The product in double, the reference every float32 product is held to.
torch::Tensor exactProduct(const torch::Tensor& a, const torch::Tensor& b) {
  return a.to(torch::kFloat64).mm(b.to(torch::kFloat64));
}

void expectNear(const torch::Tensor& actual, const torch::Tensor& expected, double tolerance) {
  ASSERT_EQ(actual.sizes(), expected.sizes());
  EXPECT_LT((actual.to(torch::kFloat64) - expected.to(torch::kFloat64)).abs().max().item<double>(), tolerance);
}

// The layers' shapes (blocks of a few hundred rows, 16-64 channels, spirals of ~9) in every transpose
// combination the kernels use, and odd sizes that leave the vector kernels remainders.
TEST(MatrixProduct, EveryTransposeAndShapeMatchesTheDoubleProduct) {
  torch::manual_seed(3);
  const std::vector<std::vector<int64_t>> shapes = {{455, 144, 16}, {16, 455, 144}, {113, 576, 64}, {7, 5, 3}, {1, 9, 1}};
  for (const auto& shape : shapes) {
    const int64_t m = shape[0], k = shape[1], n = shape[2];
    for (const bool transposeA : {false, true}) {
      for (const bool transposeB : {false, true}) {
        const torch::Tensor a = transposeA ? torch::randn({k, m}).t() : torch::randn({m, k});
        const torch::Tensor b = transposeB ? torch::randn({n, k}).t() : torch::randn({k, n});
        const torch::Tensor out = torch::empty({m, n});
        multiplyInto(out, a, b);
        expectNear(out, exactProduct(a, b), 1e-4 * static_cast<double>(k));
      }
    }
  }
}

// Outputs come from torch::empty: a product with beta 0 must overwrite whatever they held, NaN included.
TEST(MatrixProduct, BetaZeroIgnoresTheOldValuesAndBetaOneAccumulates) {
  torch::manual_seed(4);
  const torch::Tensor a = torch::randn({40, 24}), b = torch::randn({24, 16});
  const torch::Tensor out = torch::full({40, 16}, std::numeric_limits<float>::quiet_NaN());
  multiplyInto(out, a, b);
  expectNear(out, exactProduct(a, b), 1e-4);
  multiplyInto(out, a, b, 1.0F);
  expectNear(out, 2 * exactProduct(a, b), 1e-4);
}

TEST(MatrixProduct, BiasIsAddedToEveryRowAndOutputViewsKeepTheirNeighbours) {
  torch::manual_seed(5);
  const torch::Tensor a = torch::randn({30, 12}), b = torch::randn({12, 8}), bias = torch::randn({8});
  const torch::Tensor whole = torch::zeros({50, 8});
  multiplyAddBias(whole.narrow(0, 10, 30), a, b, bias);
  expectNear(whole.narrow(0, 10, 30), exactProduct(a, b) + bias.to(torch::kFloat64), 1e-4);
  EXPECT_EQ(whole.narrow(0, 0, 10).abs().sum().item<float>(), 0.0F);
  EXPECT_EQ(whole.narrow(0, 40, 10).abs().sum().item<float>(), 0.0F);
}

// Double (the gradient checks) and layouts without a unit stride go to torch; the result is the same, and beta
// 0 overwrites NaNs there too.
TEST(MatrixProduct, DoubleAndStridedInputsFallBackToTorch) {
  torch::manual_seed(6);
  const torch::Tensor a = torch::randn({20, 10}, torch::kFloat64), b = torch::randn({10, 6}, torch::kFloat64);
  const torch::Tensor out = torch::full({20, 6}, std::numeric_limits<double>::quiet_NaN(), torch::kFloat64);
  multiplyInto(out, a, b);
  EXPECT_LT((out - a.mm(b)).abs().max().item<double>(), 1e-12);
  const torch::Tensor everyOther = torch::randn({20, 20}).slice(1, 0, 20, 2);  // strides (20, 2)
  const torch::Tensor single = torch::empty({20, 6});
  multiplyInto(single, everyOther, b.to(torch::kFloat32));
  expectNear(single, exactProduct(everyOther, b), 1e-4);
}

TEST(MatrixProduct, MismatchedShapesThrowNamingThem) {
  const torch::Tensor out = torch::empty({4, 3});
  try {
    multiplyInto(out, torch::ones({4, 5}), torch::ones({6, 3}));
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("[4, 5] x [6, 3]"), std::string::npos) << error.what();
  }
}

// The kernels call it on torch's threads and on the caller: the same blocks give the same bits either way,
// so a network's results do not depend on the thread count.
TEST(MatrixProduct, ResultsAreTheSameOnWorkerThreadsAndOnTheCaller) {
  torch::manual_seed(7);
  const torch::Tensor a = torch::randn({8 * 200, 96}), b = torch::randn({96, 32});
  const torch::Tensor onCaller = torch::empty({8 * 200, 32}), onWorkers = torch::empty({8 * 200, 32});
  {
    const ScopedThreadCount threads(2);
    for (int64_t block = 0; block < 8; ++block) {
      multiplyInto(onCaller.narrow(0, block * 200, 200), a.narrow(0, block * 200, 200), b);
    }
    parallelChunks(8, 1, [&](int64_t begin, int64_t end) {
      for (int64_t block = begin; block < end; ++block) {
        multiplyInto(onWorkers.narrow(0, block * 200, 200), a.narrow(0, block * 200, 200), b);
      }
    });
    EXPECT_EQ(at::get_num_threads(), 2);  // the product's single-threaded call restores the team size
  }
  EXPECT_TRUE(torch::equal(onCaller, onWorkers));
}

}  // namespace
}  // namespace n3dmm
