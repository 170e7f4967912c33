#include "model/nn/spiral_conv.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "model/geometry/spiral_ordering.h"
#include "model/nn/cpu_parallel.h"
#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

// A 4 x 3 grid: boundary vertices have short spirals, so the set mixes real neighbours and padding.
SpiralSet gridSpirals() {
  SpiralOptions options;
  options.length = 7;
  return buildSpirals(testing::gridMesh(4, 3), options);
}

torch::Tensor spiralTensor(const SpiralSet& spirals) {
  std::vector<int64_t> values(spirals.indices.begin(), spirals.indices.end());
  return torch::tensor(values, torch::kInt64);
}

SpiralConv makeConv(const SpiralSet& spirals, int64_t in, int64_t out, bool elu) {
  return SpiralConv(
      SpiralConvOptions(in, out, spiralTensor(spirals), static_cast<int64_t>(spirals.vertexCount), spirals.length)
          .elu(elu));
}

TEST(SpiralConv, EqualsHandComputedGatherAndProduct) {
  const SpiralSet spirals = gridSpirals();
  ASSERT_GT(spirals.paddedCount, 0u);
  const int64_t v = static_cast<int64_t>(spirals.vertexCount), l = spirals.length, in = 3, out = 5;
  torch::manual_seed(3);
  SpiralConv conv = makeConv(spirals, in, out, false);
  conv->to(torch::kFloat64);
  const torch::Tensor x = torch::randn({2, v, in}, torch::kFloat64);
  const torch::Tensor y = conv->forward(x);
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, v, out}));

  const auto w = conv->linear()->weight.accessor<double, 2>();
  const auto bias = conv->linear()->bias.accessor<double, 1>();
  const auto xs = x.accessor<double, 3>();
  const auto ys = y.accessor<double, 3>();
  for (int64_t b = 0; b < 2; ++b) {
    for (int64_t vertex = 0; vertex < v; ++vertex) {
      for (int64_t o = 0; o < out; ++o) {
        double expected = bias[o];
        for (int64_t slot = 0; slot < l; ++slot) {
          const int32_t neighbour = spirals.spiral(static_cast<size_t>(vertex))[slot];
          if (neighbour == spirals.paddingIndex()) continue;
          for (int64_t c = 0; c < in; ++c) expected += w[o][slot * in + c] * xs[b][neighbour][c];
        }
        EXPECT_NEAR(ys[b][vertex][o], expected, 1e-12)
            << "sample " << b << " vertex " << vertex << " output " << o;
      }
    }
  }
}

TEST(SpiralConv, EluIsAppliedToTheLinearMap) {
  const SpiralSet spirals = gridSpirals();
  torch::manual_seed(4);
  SpiralConv linearOnly = makeConv(spirals, 2, 4, false);
  SpiralConv withElu = makeConv(spirals, 2, 4, true);
  {
    torch::NoGradGuard noGrad;
    withElu->linear()->weight.copy_(linearOnly->linear()->weight);
    withElu->linear()->bias.copy_(linearOnly->linear()->bias);
  }
  const torch::Tensor x = torch::randn({3, static_cast<int64_t>(spirals.vertexCount), 2});
  EXPECT_TRUE(torch::allclose(withElu->forward(x), torch::elu(linearOnly->forward(x)), 1e-6, 1e-6));
}

TEST(SpiralConv, PaddingSlotsContributeNothing) {
  const SpiralSet spirals = gridSpirals();
  const int64_t v = static_cast<int64_t>(spirals.vertexCount), l = spirals.length, in = 2;
  torch::manual_seed(5);
  SpiralConv conv = makeConv(spirals, in, 3, false);
  const torch::Tensor x = torch::randn({1, v, in});
  const torch::Tensor before = conv->forward(x);
  {
    // Huge weights on the last slot: only vertices with a real neighbour there may change.
    torch::NoGradGuard noGrad;
    conv->linear()->weight.narrow(1, (l - 1) * in, in).fill_(1e6);
  }
  const torch::Tensor after = conv->forward(x);
  int padded = 0, real = 0;
  for (int64_t vertex = 0; vertex < v; ++vertex) {
    const bool isPadding = spirals.spiral(static_cast<size_t>(vertex))[l - 1] == spirals.paddingIndex();
    const bool changed = !torch::equal(before[0][vertex], after[0][vertex]);
    EXPECT_EQ(changed, !isPadding) << "vertex " << vertex;
    (isPadding ? padded : real) += 1;
  }
  EXPECT_GT(padded, 0);
  EXPECT_GT(real, 0);
}

// Central differences of loss = sum(y * r) in double, for the input and the weights.
TEST(SpiralConv, GradientsMatchFiniteDifferencesInDouble) {
  const SpiralSet spirals = gridSpirals();
  const int64_t v = static_cast<int64_t>(spirals.vertexCount), in = 3, out = 2;
  torch::manual_seed(6);
  SpiralConv conv = makeConv(spirals, in, out, true);
  conv->to(torch::kFloat64);
  const torch::Tensor x = torch::randn({2, v, in}, torch::kFloat64).requires_grad_(true);
  const torch::Tensor r = torch::randn({2, v, out}, torch::kFloat64);
  (conv->forward(x) * r).sum().backward();
  const torch::Tensor gradX = x.grad().clone(), gradW = conv->linear()->weight.grad().clone();
  const torch::Tensor gradB = conv->linear()->bias.grad().clone();

  auto loss = [&](const torch::Tensor& input) {
    torch::NoGradGuard noGrad;
    return (conv->forward(input) * r).sum().item<double>();
  };
  const double eps = 1e-6;
  torch::Tensor probe = x.detach().clone();
  auto flat = probe.view({-1});
  for (int64_t i = 0; i < flat.numel(); ++i) {
    const double saved = flat[i].item<double>();
    flat[i] = saved + eps;
    const double plus = loss(probe);
    flat[i] = saved - eps;
    const double minus = loss(probe);
    flat[i] = saved;
    EXPECT_NEAR(gradX.view({-1})[i].item<double>(), (plus - minus) / (2 * eps), 1e-7) << "input " << i;
  }
  for (torch::Tensor* parameter : {&conv->linear()->weight, &conv->linear()->bias}) {
    const torch::Tensor analytic = parameter == &conv->linear()->weight ? gradW : gradB;
    auto values = parameter->view({-1});
    for (int64_t i = 0; i < values.numel(); ++i) {
      torch::NoGradGuard noGrad;
      const double saved = values[i].item<double>();
      values[i] = saved + eps;
      const double plus = loss(x.detach());
      values[i] = saved - eps;
      const double minus = loss(x.detach());
      values[i] = saved;
      EXPECT_NEAR(analytic.view({-1})[i].item<double>(), (plus - minus) / (2 * eps), 1e-7)
          << "parameter " << i;
    }
  }
}

TEST(SpiralConv, BatchSamplesAreIndependent) {
  const SpiralSet spirals = gridSpirals();
  const int64_t v = static_cast<int64_t>(spirals.vertexCount);
  torch::manual_seed(7);
  SpiralConv conv = makeConv(spirals, 4, 6, true);
  const torch::Tensor x = torch::randn({5, v, 4});
  const torch::Tensor batch = conv->forward(x);
  for (int64_t b = 0; b < 5; ++b) EXPECT_TRUE(torch::equal(batch[b], conv->forward(x.narrow(0, b, 1))[0]));
}

// The spiral convolution written with torch operations: pad with a zero vertex, gather, one linear map.
torch::Tensor composedConv(const torch::Tensor& x, const torch::Tensor& spirals, int64_t length,
                           const torch::Tensor& weight, const torch::Tensor& bias, bool elu) {
  const int64_t batch = x.size(0), v = x.size(1), in = x.size(2);
  const torch::Tensor padded = torch::constant_pad_nd(x, {0, 0, 0, 1});
  const torch::Tensor gathered = torch::gather(padded, 1, spirals.unsqueeze(2).expand({batch, v * length, in}));
  const torch::Tensor y = torch::linear(gathered.reshape({batch, v, length * in}), weight, bias);
  return elu ? torch::elu(y) : y;
}

// Layers that narrow (Cout < Cin, the decoder's last) and layers that widen take different paths: both
// give the composed convolution's output and gradients, with shared and with per-sample spirals.
TEST(SpiralConv, NarrowingAndWideningLayersMatchTheComposedConvolution) {
  const ScopedThreadCount threads(2);  // samples split over threads, per-thread weight gradients summed
  const SpiralSet spirals = gridSpirals();
  const int64_t v = static_cast<int64_t>(spirals.vertexCount), l = spirals.length;
  const torch::Tensor shared = spiralTensor(spirals);
  torch::manual_seed(8);
  // Any indices in 0..V are valid per-sample spirals; V is the padding vertex.
  const torch::Tensor perSample = torch::randint(0, v + 1, {3, v * l}, torch::kInt64);
  for (const auto& [in, out] : {std::pair<int64_t, int64_t>{5, 2}, {16, 3}, {2, 6}}) {
    for (const bool elu : {false, true}) {
      for (const bool ownSpirals : {false, true}) {
        SCOPED_TRACE(std::to_string(in) + " -> " + std::to_string(out) + (elu ? ", ELU" : "") +
                     (ownSpirals ? ", per-sample spirals" : ""));
        SpiralConv conv = makeConv(spirals, in, out, elu);
        conv->to(torch::kFloat64);
        const torch::Tensor x = torch::randn({3, v, in}, torch::kFloat64).requires_grad_(true);
        const torch::Tensor r = torch::randn({3, v, out}, torch::kFloat64);
        const torch::Tensor y = ownSpirals ? conv->forward(x, perSample) : conv->forward(x);
        (y * r).sum().backward();

        const torch::Tensor xRef = x.detach().clone().requires_grad_(true);
        const torch::Tensor weight = conv->linear()->weight.detach().clone().requires_grad_(true);
        const torch::Tensor bias = conv->linear()->bias.detach().clone().requires_grad_(true);
        const torch::Tensor indices = ownSpirals ? perSample : shared.unsqueeze(0).expand({3, v * l});
        const torch::Tensor expected = composedConv(xRef, indices, l, weight, bias, elu);
        (expected * r).sum().backward();
        EXPECT_LT((y - expected).abs().max().item<double>(), 1e-12);
        EXPECT_LT((x.grad() - xRef.grad()).abs().max().item<double>(), 1e-12);
        EXPECT_LT((conv->linear()->weight.grad() - weight.grad()).abs().max().item<double>(), 1e-12);
        EXPECT_LT((conv->linear()->bias.grad() - bias.grad()).abs().max().item<double>(), 1e-12);
      }
    }
  }
}

TEST(SpiralConv, RejectsMismatchedInputsAndIndices) {
  const SpiralSet spirals = gridSpirals();
  const int64_t v = static_cast<int64_t>(spirals.vertexCount);
  SpiralConv conv = makeConv(spirals, 3, 2, true);
  EXPECT_THROW(conv->forward(torch::zeros({1, v + 1, 3})), std::invalid_argument);
  EXPECT_THROW(conv->forward(torch::zeros({1, v, 4})), std::invalid_argument);
  EXPECT_THROW(conv->forward(torch::zeros({v, 3})), std::invalid_argument);
  torch::Tensor outOfRange = spiralTensor(spirals);
  outOfRange[0] = v + 1;
  EXPECT_THROW(SpiralConv(SpiralConvOptions(3, 2, outOfRange, v, spirals.length)), std::invalid_argument);
  EXPECT_THROW(SpiralConv(SpiralConvOptions(3, 2, spiralTensor(spirals), v, spirals.length + 1)),
               std::invalid_argument);
}

}  // namespace
}  // namespace n3dmm
