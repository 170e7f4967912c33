#include "model/nn/cheb_conv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "model/nn/cpu_parallel.h"
#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

// The scaled Laplacian as a dense matrix, built from the triangles independently of the library.
torch::Tensor denseScaledLaplacian(const Mesh& mesh) {
  const auto v = static_cast<int64_t>(mesh.vertexCount());
  torch::Tensor adjacency = torch::zeros({v, v}, torch::kFloat64);
  for (const Triangle& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      adjacency[t[k]][t[(k + 1) % 3]] = 1.0;
      adjacency[t[(k + 1) % 3]][t[k]] = 1.0;
    }
  }
  const torch::Tensor inverseRoot = adjacency.sum(1).pow(-0.5);
  const torch::Tensor laplacian =
      torch::eye(v, torch::kFloat64) - inverseRoot.unsqueeze(1) * adjacency * inverseRoot.unsqueeze(0);
  return laplacian - torch::eye(v, torch::kFloat64);  // 2 L / lmax - I with lmax = 2
}

// The library's compressed rows as a dense matrix (its float32 values, exactly).
torch::Tensor denseOf(const ScaledLaplacian& laplacian) {
  const int64_t v = laplacian.vertexCount;
  torch::Tensor dense = torch::zeros({v, v}, torch::kFloat64);
  const auto rowStart = laplacian.rowStart.accessor<int64_t, 1>();
  for (int64_t r = 0; r < v; ++r) {
    for (int64_t e = rowStart[r]; e < rowStart[r + 1]; ++e) {
      dense[r][laplacian.columns[e].item<int64_t>()] = laplacian.values[e].item<double>();
    }
  }
  return dense;
}

TEST(ChebConv, ScaledLaplacianMatchesTheDenseDefinitionAndIsSymmetric) {
  const Mesh mesh = testing::gridMesh(4, 3);
  const ScaledLaplacian laplacian = scaledLaplacian(mesh);
  ASSERT_EQ(laplacian.vertexCount, static_cast<int64_t>(mesh.vertexCount()));
  const torch::Tensor dense = denseOf(laplacian);
  const torch::Tensor expected = denseScaledLaplacian(mesh);
  EXPECT_LT((dense - expected).abs().max().item<double>(), 1e-7);
  EXPECT_TRUE(torch::allclose(dense, dense.t()));
  // The normalised Laplacian's eigenvalues lie in [0, 2], so the scaled one's lie in [-1, 1].
  const torch::Tensor eigenvalues = torch::linalg::eigvalsh(expected, "L");
  EXPECT_GE(eigenvalues.min().item<double>(), -1 - 1e-9);
  EXPECT_LE(eigenvalues.max().item<double>(), 1 + 1e-9);
}

// Both ways the layer computes: terms first (Cout >= Cin) and weights first (Cout < Cin).
TEST(ChebConv, EqualsTheChebyshevRecurrenceOnADenseLaplacian) {
  const Mesh mesh = testing::gridMesh(5, 4);
  const auto v = static_cast<int64_t>(mesh.vertexCount());
  const int64_t order = 4;
  const torch::Tensor l = denseOf(scaledLaplacian(mesh));
  for (const auto& [in, out] : {std::pair<int64_t, int64_t>{3, 4}, {5, 2}}) {
    SCOPED_TRACE(std::to_string(in) + " -> " + std::to_string(out) + " channels");
    torch::manual_seed(11);
    ChebConv conv(ChebConvOptions(in, out, scaledLaplacian(mesh)).order(order).elu(false));
    conv->to(torch::kFloat64);
    const torch::Tensor x = torch::randn({2, v, in}, torch::kFloat64);
    const torch::Tensor y = conv->forward(x);
    ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, v, out}));

    std::vector<torch::Tensor> terms{x, torch::matmul(l, x)};
    for (int64_t k = 2; k < order; ++k) terms.push_back(2 * torch::matmul(l, terms[k - 1]) - terms[k - 2]);
    const torch::Tensor weight = conv->linear()->weight;  // [out, order * in], term major
    torch::Tensor expected = conv->linear()->bias.view({1, 1, out}).expand({2, v, out}).clone();
    for (int64_t k = 0; k < order; ++k) {
      expected += torch::matmul(terms[k], weight.narrow(1, k * in, in).t());
    }
    EXPECT_LT((y - expected).abs().max().item<double>(), 1e-12);

    ChebConv withElu(ChebConvOptions(in, out, scaledLaplacian(mesh)).order(order).elu(true));
    withElu->to(torch::kFloat64);
    {
      torch::NoGradGuard noGrad;
      withElu->linear()->weight.copy_(conv->linear()->weight);
      withElu->linear()->bias.copy_(conv->linear()->bias);
    }
    EXPECT_LT((withElu->forward(x) - torch::elu(expected)).abs().max().item<double>(), 1e-12);
  }
}

// A mesh large enough that the layer's linear map runs in several row blocks on every thread: output and
// all gradients equal the dense recurrence's, differentiated by torch, both ways of computing.
TEST(ChebConv, RowBlockedProductsMatchTheDenseRecurrenceAndItsGradients) {
  const ScopedThreadCount threads(2);
  const Mesh mesh = testing::gridMesh(40, 40);
  const auto v = static_cast<int64_t>(mesh.vertexCount());
  const int64_t order = 3;
  const torch::Tensor l = denseOf(scaledLaplacian(mesh));
  for (const auto& [in, out] : {std::pair<int64_t, int64_t>{3, 5}, {6, 2}}) {
    SCOPED_TRACE(std::to_string(in) + " -> " + std::to_string(out) + " channels");
    torch::manual_seed(15);
    ChebConv conv(ChebConvOptions(in, out, scaledLaplacian(mesh)).order(order).elu(true));
    conv->to(torch::kFloat64);
    const torch::Tensor x = torch::randn({2, v, in}, torch::kFloat64).requires_grad_(true);
    const torch::Tensor r = torch::randn({2, v, out}, torch::kFloat64);
    (conv->forward(x) * r).sum().backward();

    const torch::Tensor xRef = x.detach().clone().requires_grad_(true);
    const torch::Tensor weight = conv->linear()->weight.detach().clone().requires_grad_(true);
    const torch::Tensor bias = conv->linear()->bias.detach().clone().requires_grad_(true);
    std::vector<torch::Tensor> terms{xRef, torch::matmul(l, xRef)};
    for (int64_t k = 2; k < order; ++k) terms.push_back(2 * torch::matmul(l, terms[k - 1]) - terms[k - 2]);
    torch::Tensor expected = bias.view({1, 1, out});
    for (int64_t k = 0; k < order; ++k) expected = expected + torch::matmul(terms[k], weight.narrow(1, k * in, in).t());
    (torch::elu(expected) * r).sum().backward();
    EXPECT_LT((x.grad() - xRef.grad()).abs().max().item<double>(), 1e-10);
    EXPECT_LT((conv->linear()->weight.grad() - weight.grad()).abs().max().item<double>(), 1e-9);
    EXPECT_LT((conv->linear()->bias.grad() - bias.grad()).abs().max().item<double>(), 1e-9);
  }
}

// A batch whose terms exceed the layer's per-group budget (11 MB per sample here, both ways of computing)
// runs in sample groups: outputs and gradients equal those of each sample on its own.
TEST(ChebConv, BatchesSplitIntoSampleGroupsEqualSamplesAlone) {
  const Mesh mesh = testing::gridMesh(33, 33);
  const auto v = static_cast<int64_t>(mesh.vertexCount());
  const int64_t order = 20, batch = 3;
  for (const auto& [in, out] : {std::pair<int64_t, int64_t>{64, 64}, {80, 64}}) {
    SCOPED_TRACE(std::to_string(in) + " -> " + std::to_string(out) + " channels");
    torch::manual_seed(14);
    ChebConv conv(ChebConvOptions(in, out, scaledLaplacian(mesh)).order(order).elu(true));
    conv->to(torch::kFloat64);
    const torch::Tensor x = torch::randn({batch, v, in}, torch::kFloat64);
    const torch::Tensor r = torch::randn({batch, v, out}, torch::kFloat64);

    const torch::Tensor input = x.clone().requires_grad_(true);
    const torch::Tensor y = conv->forward(input);
    (y * r).sum().backward();
    const torch::Tensor weightGradient = conv->linear()->weight.grad().clone();

    conv->zero_grad();
    for (int64_t b = 0; b < batch; ++b) {
      const torch::Tensor sample = x.narrow(0, b, 1).clone().requires_grad_(true);
      const torch::Tensor alone = conv->forward(sample);
      (alone * r.narrow(0, b, 1)).sum().backward();
      EXPECT_LT((y.narrow(0, b, 1) - alone).abs().max().item<double>(), 1e-12) << "sample " << b;
      EXPECT_LT((input.grad().narrow(0, b, 1) - sample.grad()).abs().max().item<double>(), 1e-12) << "sample " << b;
    }
    EXPECT_LT((weightGradient - conv->linear()->weight.grad()).abs().max().item<double>(), 1e-9);
  }
}

// Without gradients a batch goes through in smaller groups (their terms fit the caches: 3 MB, here 3 of the
// 8 samples of 836 KB each) than the training budget's (16 MB, all 8 at once): the outputs are the same.
TEST(ChebConv, InferenceGroupsGiveTheOutputsOfTheTrainingGroups) {
  const Mesh mesh = testing::gridMesh(33, 33);
  const auto v = static_cast<int64_t>(mesh.vertexCount());
  for (const auto& [in, out] : {std::pair<int64_t, int64_t>{16, 16}, {16, 3}}) {
    SCOPED_TRACE(std::to_string(in) + " -> " + std::to_string(out) + " channels");
    torch::manual_seed(15);
    ChebConv conv(ChebConvOptions(in, out, scaledLaplacian(mesh)).order(6).elu(true));
    conv->to(torch::kFloat64);
    const torch::Tensor x = torch::randn({8, v, in}, torch::kFloat64);
    const torch::Tensor training = conv->forward(x.clone().requires_grad_(true));
    torch::Tensor inference;
    {
      torch::NoGradGuard noGrad;
      inference = conv->forward(x);
    }
    EXPECT_LT((training.detach() - inference).abs().max().item<double>(), 1e-12);
  }
}

// Selects one build of the hand-written kernels for a scope.
class ScopedKernelInstructions {
 public:
  explicit ScopedKernelInstructions(KernelInstructions instructions) : previous_(kernelInstructions()) {
    setKernelInstructions(instructions);
  }
  ~ScopedKernelInstructions() { setKernelInstructions(previous_); }
  ScopedKernelInstructions(const ScopedKernelInstructions&) = delete;
  ScopedKernelInstructions& operator=(const ScopedKernelInstructions&) = delete;

 private:
  KernelInstructions previous_;
};

// The networks' layers in float32 at the widths the kernels compile for (3, 16 and 32 channels; terms first and
// weights first): each build of the kernels gives the dense float64 recurrence's output and input gradient.
TEST(ChebConv, BothKernelBuildsMatchTheDenseRecurrenceInFloat32) {
  const Mesh mesh = testing::gridMesh(12, 10);
  const auto v = static_cast<int64_t>(mesh.vertexCount());
  const int64_t order = 6;
  const torch::Tensor l = denseOf(scaledLaplacian(mesh));
  std::vector<KernelInstructions> builds{KernelInstructions::baseline};
  if (cpuHasAvx2AndFma()) builds.push_back(KernelInstructions::avx2);
  for (const KernelInstructions build : builds) {
    const ScopedKernelInstructions selected(build);
    for (const auto& [in, out] : {std::pair<int64_t, int64_t>{3, 16}, {16, 32}, {16, 3}}) {
      SCOPED_TRACE(kernelInstructionsName(build) + ", " + std::to_string(in) + " -> " + std::to_string(out));
      torch::manual_seed(16);
      ChebConv conv(ChebConvOptions(in, out, scaledLaplacian(mesh)).order(order).elu(false));
      const torch::Tensor x = torch::randn({2, v, in}).requires_grad_(true);
      const torch::Tensor r = torch::randn({2, v, out});
      const torch::Tensor y = conv->forward(x);
      (y * r).sum().backward();

      const torch::Tensor xRef = x.detach().to(torch::kFloat64).requires_grad_(true);
      std::vector<torch::Tensor> terms{xRef, torch::matmul(l, xRef)};
      for (int64_t k = 2; k < order; ++k) terms.push_back(2 * torch::matmul(l, terms[k - 1]) - terms[k - 2]);
      const torch::Tensor weight = conv->linear()->weight.detach().to(torch::kFloat64);
      torch::Tensor expected = conv->linear()->bias.detach().to(torch::kFloat64).view({1, 1, out});
      for (int64_t k = 0; k < order; ++k) expected = expected + torch::matmul(terms[k], weight.narrow(1, k * in, in).t());
      (expected * r.to(torch::kFloat64)).sum().backward();
      EXPECT_LT((y.to(torch::kFloat64) - expected).abs().max().item<double>(), 1e-5);
      EXPECT_LT((x.grad().to(torch::kFloat64) - xRef.grad()).abs().max().item<double>(), 1e-4);
    }
  }
}

// Central differences of loss = sum(y * r) in double for the input and every weight, and the gradient
// of an input-gradient penalty (the GAN critic's), which differentiates the product's backward again.
void expectGradientsMatchFiniteDifferences(int64_t in, int64_t out) {
  SCOPED_TRACE(std::to_string(in) + " -> " + std::to_string(out) + " channels");
  const Mesh mesh = testing::gridMesh(4, 3);
  const auto v = static_cast<int64_t>(mesh.vertexCount());
  torch::manual_seed(12);
  ChebConv conv(ChebConvOptions(in, out, scaledLaplacian(mesh)).order(5).elu(true));
  conv->to(torch::kFloat64);
  const torch::Tensor x = torch::randn({2, v, in}, torch::kFloat64);
  const torch::Tensor r = torch::randn({2, v, out}, torch::kFloat64);
  auto loss = [&](const torch::Tensor& input) { return (conv->forward(input) * r).sum(); };
  auto penalty = [&](const torch::Tensor& input) {
    const torch::Tensor probe = input.detach().clone().requires_grad_(true);
    const torch::Tensor gradient = torch::autograd::grad({loss(probe)}, {probe}, {}, true, true)[0];
    return gradient.pow(2).sum();
  };
  const double eps = 1e-6;
  for (const bool first : {true, false}) {
    SCOPED_TRACE(first ? "first order" : "gradient penalty");
    conv->zero_grad();
    const torch::Tensor input = x.clone().requires_grad_(true);
    (first ? loss(input) : penalty(input)).backward();
    auto evaluate = [&](const torch::Tensor& at) {
      if (first) {
        torch::NoGradGuard noGrad;
        return loss(at).item<double>();
      }
      return penalty(at).item<double>();
    };
    if (first) {
      const torch::Tensor analytic = input.grad().view({-1});
      torch::Tensor probe = x.clone();
      auto flat = probe.view({-1});
      for (int64_t i = 0; i < flat.numel(); i += 3) {
        const double saved = flat[i].item<double>();
        flat[i] = saved + eps;
        const double plus = evaluate(probe);
        flat[i] = saved - eps;
        const double minus = evaluate(probe);
        flat[i] = saved;
        EXPECT_NEAR(analytic[i].item<double>(), (plus - minus) / (2 * eps), 1e-6) << "input " << i;
      }
    }
    for (torch::Tensor* parameter : {&conv->linear()->weight, &conv->linear()->bias}) {
      const torch::Tensor& grad = parameter->grad();
      auto values = parameter->view({-1});
      const torch::Tensor analytic = grad.defined() ? grad.view({-1}).clone() : torch::zeros_like(values);
      for (int64_t i = 0; i < values.numel(); i += 2) {
        double saved = 0;
        {
          torch::NoGradGuard noGrad;
          saved = values[i].item<double>();
          values[i] = saved + eps;
        }
        const double plus = evaluate(x);
        {
          torch::NoGradGuard noGrad;
          values[i] = saved - eps;
        }
        const double minus = evaluate(x);
        {
          torch::NoGradGuard noGrad;
          values[i] = saved;
        }
        EXPECT_NEAR(analytic[i].item<double>(), (plus - minus) / (2 * eps), 1e-5) << "parameter " << i;
      }
    }
  }
}

TEST(ChebConv, FirstAndSecondOrderGradientsMatchFiniteDifferences) {
  expectGradientsMatchFiniteDifferences(2, 3);  // terms first
  expectGradientsMatchFiniteDifferences(3, 2);  // weights first
}

TEST(ChebConv, OrderOneIsAPerVertexLinearMap) {
  const Mesh mesh = testing::gridMesh(3, 3);
  torch::manual_seed(13);
  ChebConv conv(ChebConvOptions(3, 2, scaledLaplacian(mesh)).order(1).elu(false));
  const torch::Tensor x = torch::randn({1, static_cast<int64_t>(mesh.vertexCount()), 3});
  EXPECT_TRUE(torch::allclose(conv->forward(x), conv->linear()->forward(x)));
}

TEST(ChebConv, RejectsMismatchedInputs) {
  const Mesh mesh = testing::gridMesh(3, 3);
  const auto v = static_cast<int64_t>(mesh.vertexCount());
  ChebConv conv(ChebConvOptions(3, 2, scaledLaplacian(mesh)).order(3).elu(true));
  EXPECT_THROW(conv->forward(torch::zeros({1, v + 1, 3})), std::invalid_argument);
  EXPECT_THROW(conv->forward(torch::zeros({1, v, 4})), std::invalid_argument);
  EXPECT_THROW(conv->forward(torch::zeros({v, 3})), std::invalid_argument);
  EXPECT_THROW(ChebConv(ChebConvOptions(3, 2, scaledLaplacian(mesh)).order(0)), std::invalid_argument);
  Mesh broken = mesh;
  broken.triangles.push_back({0, 1, static_cast<int32_t>(v)});
  EXPECT_THROW(scaledLaplacian(broken), std::invalid_argument);
}

}  // namespace
}  // namespace n3dmm
