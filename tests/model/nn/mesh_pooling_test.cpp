#include "model/nn/mesh_pooling.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "model/geometry/hierarchy_spirals.h"
#include "model/geometry/mesh_hierarchy.h"
#include "model/nn/mesh_operators.h"
#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

struct Pyramid {
  MeshHierarchy hierarchy;
  MeshOperators operators;
};

// An open grid: boundaries, and levels whose up-sampling rows have 1 to 3 weights.
Pyramid smallPyramid() {
  Pyramid pyramid;
  pyramid.hierarchy = buildMeshHierarchy(testing::gridMesh(10, 8, 0.3f), {3, 2});
  pyramid.operators = buildMeshOperators(pyramid.hierarchy, buildHierarchySpirals(pyramid.hierarchy, {}));
  return pyramid;
}

UpSample upSampleOf(const MeshOperators& operators, size_t level) {
  return UpSample(operators.upIndices[level], operators.upWeights[level], operators.vertexCounts[level + 1]);
}

TEST(MeshPooling, DownSamplingKeepsTheKeptVertices) {
  const Pyramid pyramid = smallPyramid();
  DownSample down(pyramid.operators.downIndices[0], pyramid.operators.vertexCounts[0]);
  const torch::Tensor x = torch::randn({2, pyramid.operators.vertexCounts[0], 5});
  const torch::Tensor y = down->forward(x);
  const std::vector<int32_t>& kept = pyramid.hierarchy.keptVertices[0];
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, static_cast<int64_t>(kept.size()), 5}));
  for (size_t j = 0; j < kept.size(); ++j) {
    EXPECT_TRUE(torch::equal(y.select(1, static_cast<int64_t>(j)), x.select(1, kept[j])))
        << "coarse vertex " << j;
  }
}

// The networks' renumbering runs on this selection: it must equal index_select in value, gradient and
// gradient of the gradient (a critic's gradient penalty differentiates through it twice).
TEST(MeshPooling, SelectingVerticesActsLikeIndexSelectToSecondOrder) {
  torch::manual_seed(9);
  const torch::Tensor rows = torch::randperm(40, torch::kInt64).narrow(0, 0, 30);
  const torch::Tensor x = torch::randn({3, 40, 4}, torch::kFloat64).requires_grad_(true);
  const torch::Tensor xRef = x.detach().clone().requires_grad_(true);
  const torch::Tensor r = torch::randn({3, 30, 4}, torch::kFloat64);
  const torch::Tensor y = selectVertices(x, rows);
  const torch::Tensor expected = xRef.index_select(1, rows);
  EXPECT_TRUE(torch::equal(y, expected));
  // d/dx of |d(y . r^2)/dx|^2 exercises the differentiable adjoint.
  const torch::Tensor grad = torch::autograd::grad({(y * y * r).sum()}, {x}, {}, true, true)[0];
  const torch::Tensor gradRef = torch::autograd::grad({(expected * expected * r).sum()}, {xRef}, {}, true, true)[0];
  EXPECT_LT((grad - gradRef).abs().max().item<double>(), 1e-12);
  grad.pow(2).sum().backward();
  gradRef.pow(2).sum().backward();
  EXPECT_LT((x.grad() - xRef.grad()).abs().max().item<double>(), 1e-12);
  EXPECT_GT(x.grad().abs().sum().item<double>(), 0.0);
}

TEST(MeshPooling, UpSamplingCopiesKeptVerticesExactlyAndInterpolatesTheRest) {
  const Pyramid pyramid = smallPyramid();
  for (size_t level = 0; level + 1 < pyramid.hierarchy.levels.size(); ++level) {
    UpSample up = upSampleOf(pyramid.operators, level);
    const torch::Tensor x = torch::randn({3, pyramid.operators.vertexCounts[level + 1], 4});
    const torch::Tensor y = up->forward(x);
    ASSERT_EQ(y.size(1), pyramid.operators.vertexCounts[level]);
    const std::vector<int32_t>& kept = pyramid.hierarchy.keptVertices[level];
    for (size_t j = 0; j < kept.size(); ++j) {
      EXPECT_TRUE(torch::equal(y.select(1, kept[j]), x.select(1, static_cast<int64_t>(j))))
          << "level " << level << " kept vertex " << kept[j];
    }
    // Every row against the sparse matrix it came from.
    const SparseMatrix& u = pyramid.hierarchy.up[level];
    std::vector<float> expected(u.rows * 4);
    for (int64_t b = 0; b < 3; ++b) {
      const torch::Tensor sample = x[b].contiguous();
      u.multiply(sample.data_ptr<float>(), 4, expected.data());
      const torch::Tensor reference = torch::from_blob(expected.data(), {static_cast<int64_t>(u.rows), 4});
      EXPECT_TRUE(torch::allclose(y[b], reference, 1e-6, 1e-6)) << "level " << level << " sample " << b;
    }
  }
}

TEST(MeshPooling, GradientsMatchFiniteDifferencesInDouble) {
  const Pyramid pyramid = smallPyramid();
  UpSample up = upSampleOf(pyramid.operators, 0);
  DownSample down(pyramid.operators.downIndices[0], pyramid.operators.vertexCounts[0]);
  up->to(torch::kFloat64);
  const int64_t coarse = pyramid.operators.vertexCounts[1], fine = pyramid.operators.vertexCounts[0];
  torch::manual_seed(11);
  const torch::Tensor r = torch::randn({2, fine, 3}, torch::kFloat64);
  const torch::Tensor rDown = torch::randn({2, coarse, 3}, torch::kFloat64);
  // Up then a weighted sum, plus down-sampling of the up-sampled signal: both adjoints in one loss.
  auto lossOf = [&](const torch::Tensor& x) {
    const torch::Tensor y = up->forward(x);
    return (y * r).sum() + (down->forward(y * y) * rDown).sum();
  };
  const torch::Tensor x = torch::randn({2, coarse, 3}, torch::kFloat64).requires_grad_(true);
  lossOf(x).backward();
  const torch::Tensor analytic = x.grad().clone();
  torch::Tensor probe = x.detach().clone();
  auto flat = probe.view({-1});
  const double eps = 1e-6;
  torch::NoGradGuard noGrad;
  for (int64_t i = 0; i < flat.numel(); ++i) {
    const double saved = flat[i].item<double>();
    flat[i] = saved + eps;
    const double plus = lossOf(probe).item<double>();
    flat[i] = saved - eps;
    const double minus = lossOf(probe).item<double>();
    flat[i] = saved;
    EXPECT_NEAR(analytic.view({-1})[i].item<double>(), (plus - minus) / (2 * eps), 1e-6) << "input " << i;
  }
}

TEST(MeshPooling, RejectsWrongVertexCountsAndIndices) {
  const Pyramid pyramid = smallPyramid();
  UpSample up = upSampleOf(pyramid.operators, 0);
  DownSample down(pyramid.operators.downIndices[0], pyramid.operators.vertexCounts[0]);
  EXPECT_THROW(up->forward(torch::zeros({1, pyramid.operators.vertexCounts[0], 3})), std::invalid_argument);
  EXPECT_THROW(down->forward(torch::zeros({1, pyramid.operators.vertexCounts[1], 3})), std::invalid_argument);
  EXPECT_THROW(DownSample(pyramid.operators.downIndices[0], 2), std::invalid_argument);
  EXPECT_THROW(UpSample(pyramid.operators.upIndices[0], pyramid.operators.upWeights[0], 1),
               std::invalid_argument);
}

}  // namespace
}  // namespace n3dmm
