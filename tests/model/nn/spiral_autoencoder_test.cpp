#include "model/nn/spiral_autoencoder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "model/geometry/mesh_hierarchy.h"
#include "model/geometry/subdivision.h"
#include "model/nn/cpu_parallel.h"

namespace n3dmm {
namespace {

// An octahedron subdivided `times` times and blown up to the unit sphere: 6, 18, 66, 258, 1026 vertices.
Mesh unitSphere(int times) {
  Mesh mesh;
  mesh.positions = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
  mesh.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int i = 0; i < times; ++i) mesh = subdivideMidpoint(mesh);
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    float* p = mesh.positions.data() + 3 * v;
    const float norm = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (int k = 0; k < 3; ++k) p[k] /= norm;
  }
  return mesh;
}

// 1,026 vertices: enough for the presets' four decimations by 4 (down to 5 vertices).
const MeshHierarchy& presetHierarchy() {
  static const MeshHierarchy hierarchy = buildMeshHierarchy(unitSphere(4), {4, 4, 4, 4});
  return hierarchy;
}

// Two levels below a 258-vertex sphere, 16 channels: small enough to train in a test.
Architecture tinyArchitecture() {
  Architecture a;
  a.preset = "custom";
  a.factors = {4, 4};
  a.encoderFilters = {16, 16};
  a.decoderFilters = {16, 16, 16};
  a.hops = {1, 1, 1};
  a.dilation = {1, 1, 1};
  a.latentSize = 8;
  a.validate();
  return a;
}

struct TinySetup {
  Mesh mesh = unitSphere(3);
  Architecture architecture = tinyArchitecture();
  MeshOperators operators = buildMeshOperators(buildMeshHierarchy(mesh, architecture.factors), architecture);
};

std::vector<int64_t> sizesOf(const torch::Tensor& t) {
  return t.sizes().vec();
}

TEST(SpiralAutoencoder, EveryLayerHasThePresetsShape) {
  for (const std::string preset : {"simple", "large", "dilated"}) {
    SCOPED_TRACE(preset);
    const Architecture a = Architecture::fromPreset(preset, 16);
    const MeshOperators operators = buildMeshOperators(presetHierarchy(), a);
    SpiralAutoencoder network(a, operators);
    const auto parameters = network->named_parameters();
    const std::vector<int64_t>& v = operators.vertexCounts;
    const std::vector<int64_t>& l = operators.spiralLengths;
    int64_t expectedCount = 0;
    size_t expectedTensors = 0;
    auto expectLinear = [&](const std::string& name, int64_t out, int64_t in) {
      ASSERT_NE(parameters.find(name + ".weight"), nullptr) << name;
      EXPECT_EQ(sizesOf(parameters[name + ".weight"]), (std::vector<int64_t>{out, in})) << name;
      EXPECT_EQ(sizesOf(parameters[name + ".bias"]), (std::vector<int64_t>{out})) << name;
      expectedCount += out * in + out;
      expectedTensors += 2;
    };
    int64_t channels = 3;
    for (size_t level = 0; level < 4; ++level) {
      expectLinear("encoder.convs." + std::to_string(level) + ".linear", a.encoderFilters[level],
                   l[level] * channels);
      channels = a.encoderFilters[level];
    }
    expectLinear("encoder.output", 16, v[4] * channels);
    expectLinear("decoder.input", v[4] * a.decoderFilters[0], 16);
    channels = a.decoderFilters[0];
    for (size_t step = 0; step < 4; ++step) {
      const size_t level = 3 - step;
      expectLinear("decoder.convs." + std::to_string(step) + ".linear", a.decoderFilters[step + 1],
                   l[level] * channels);
      channels = a.decoderFilters[step + 1];
    }
    expectLinear("decoder.output.linear", 3, l[0] * channels);
    EXPECT_EQ(parameters.size(), expectedTensors);
    EXPECT_EQ(parameterCount(*network), expectedCount);

    const torch::Tensor x = torch::randn({2, v[0], 3});
    const torch::Tensor z = network->encode(x);
    EXPECT_EQ(sizesOf(z), (std::vector<int64_t>{2, 16}));
    EXPECT_EQ(sizesOf(network->decode(z)), (std::vector<int64_t>{2, v[0], 3}));
    EXPECT_EQ(sizesOf(network->forward(x)), (std::vector<int64_t>{2, v[0], 3}));
  }
}

TEST(SpiralAutoencoder, EncoderServesAsACriticWithOneOutput) {
  const Architecture a = Architecture::fromPreset("simple", 16);
  const MeshOperators operators = buildMeshOperators(presetHierarchy(), a);
  SpiralEncoder critic(a, operators, 1);
  EXPECT_EQ(sizesOf(critic->forward(torch::randn({3, operators.vertexCounts[0], 3}))),
            (std::vector<int64_t>{3, 1}));
}

TEST(SpiralAutoencoder, GradientsReachEveryParameter) {
  const Architecture a = Architecture::fromPreset("simple", 16);
  const MeshOperators operators = buildMeshOperators(presetHierarchy(), a);
  torch::manual_seed(1);
  SpiralAutoencoder network(a, operators);
  const torch::Tensor x = torch::randn({2, operators.vertexCounts[0], 3});
  torch::l1_loss(network->forward(x), x).backward();
  for (const auto& item : network->named_parameters()) {
    const torch::Tensor& grad = item.value().grad();
    ASSERT_TRUE(grad.defined()) << item.key();
    EXPECT_TRUE(torch::isfinite(grad).all().item<bool>()) << item.key();
    EXPECT_EQ(grad.eq(0).sum().item<int64_t>(), 0) << item.key() << " has entries without gradient";
  }
}

TEST(SpiralAutoencoder, OverfitsFourMeshes) {
  const TinySetup setup;
  const int64_t v = setup.operators.vertexCounts[0];
  // Four smooth shapes: the sphere stretched along each axis differently and given a bump, centred on
  // their mean and scaled to unit spread like normalised data.
  const torch::Tensor base =
      torch::from_blob(const_cast<float*>(setup.mesh.positions.data()), {v, 3}).clone();
  std::vector<torch::Tensor> shapes;
  for (int i = 0; i < 4; ++i) {
    const torch::Tensor stretch = torch::tensor({1.0f + 0.3f * i, 1.2f - 0.2f * i, 0.8f + 0.1f * (i % 2)});
    const torch::Tensor bump = torch::exp(-4 * (base - base[i * 20]).pow(2).sum(1, true)) * base * 0.5;
    shapes.push_back(base * stretch + bump);
  }
  torch::Tensor data = torch::stack(shapes);
  data = (data - data.mean(0)) / data.std();

  torch::manual_seed(2);
  SpiralAutoencoder network(setup.architecture, setup.operators);
  torch::optim::Adam optimiser(network->parameters(), torch::optim::AdamOptions(1e-3));
  double first = 0, last = 0;
  for (int step = 0; step < 400; ++step) {
    optimiser.zero_grad();
    torch::Tensor loss = torch::l1_loss(network->forward(data), data);
    loss.backward();
    optimiser.step();
    if (step == 0) first = loss.item<double>();
    last = loss.item<double>();
  }
  EXPECT_LT(last, first / 10) << "first loss " << first << ", last " << last;
}

// A WGAN-GP critic differentiates its input gradient again: the penalty's weight gradients must match
// central differences of the penalty itself (double precision, a few weights of every kind).
class CriticGradientPenalty : public ::testing::TestWithParam<const char*> {};

TEST_P(CriticGradientPenalty, IsDifferentiable) {
  Architecture a = tinyArchitecture();
  a.encoderFilters = {4, 4};
  a.convolution = GetParam();
  a.chebOrder = 3;
  const Mesh mesh = unitSphere(2);
  const MeshOperators operators = buildMeshOperators(buildMeshHierarchy(mesh, a.factors), a);
  torch::manual_seed(8);
  SpiralEncoder critic(a, operators, 1);
  critic->to(torch::kFloat64);
  const torch::Tensor x = torch::randn({2, operators.vertexCounts[0], 3}, torch::kFloat64);
  auto penalty = [&] {
    const torch::Tensor input = x.clone().requires_grad_(true);
    const torch::Tensor gradient =
        torch::autograd::grad({critic->forward(input).sum()}, {input}, {}, true, true)[0];
    return (gradient.pow(2).sum(2).sum(1) - 1).pow(2).sum();
  };
  critic->zero_grad();
  penalty().backward();
  const double eps = 1e-6;
  for (const auto& item : critic->named_parameters()) {
    torch::Tensor values = item.value().view({-1});
    // The output bias does not enter the input gradient: no gradient is the right answer there.
    const torch::Tensor& grad = item.value().grad();
    const torch::Tensor analytic = grad.defined() ? grad.view({-1}).clone() : torch::zeros_like(values);
    for (const int64_t i : {int64_t{0}, values.numel() / 2, values.numel() - 1}) {
      double saved = 0, plus = 0, minus = 0;
      {
        torch::NoGradGuard noGrad;
        saved = values[i].item<double>();
        values[i] = saved + eps;
      }
      plus = penalty().item<double>();
      {
        torch::NoGradGuard noGrad;
        values[i] = saved - eps;
      }
      minus = penalty().item<double>();
      {
        torch::NoGradGuard noGrad;
        values[i] = saved;
      }
      const double expected = (plus - minus) / (2 * eps);
      EXPECT_NEAR(analytic[i].item<double>(), expected, 1e-6 * std::max(1.0, std::abs(expected)))
          << item.key() << "[" << i << "]";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(SpiralAutoencoder, CriticGradientPenalty, ::testing::Values("spiral", "cheb"));

// COMA's network in the same skeleton: Chebyshev layers of order 6 with the simple preset's filters, so
// the two operators compare at equal latent size and similar parameter counts.
TEST(SpiralAutoencoder, ComaPresetHasChebyshevLayersOfOrderSix) {
  const Architecture coma = Architecture::fromPreset("coma", 8);
  EXPECT_EQ(coma.convolution, "cheb");
  EXPECT_EQ(coma.chebOrder, 6);
  const Architecture simple = Architecture::fromPreset("simple", 8);
  EXPECT_EQ(coma.encoderFilters, simple.encoderFilters);
  EXPECT_EQ(coma.decoderFilters, simple.decoderFilters);
  const MeshOperators operators = buildMeshOperators(presetHierarchy(), coma);
  SpiralAutoencoder network(coma, operators);
  const auto parameters = network->named_parameters();
  int64_t channels = 3;
  for (size_t level = 0; level < 4; ++level) {
    const std::string name = "encoder.convs." + std::to_string(level) + ".linear.weight";
    EXPECT_EQ(sizesOf(parameters[name]), (std::vector<int64_t>{coma.encoderFilters[level], 6 * channels})) << name;
    channels = coma.encoderFilters[level];
  }
  EXPECT_EQ(sizesOf(parameters["decoder.output.linear.weight"]), (std::vector<int64_t>{3, 6 * 16}));
  const torch::Tensor x = torch::randn({2, operators.vertexCounts[0], 3});
  EXPECT_EQ(sizesOf(network->forward(x)), (std::vector<int64_t>{2, operators.vertexCounts[0], 3}));
  torch::l1_loss(network->forward(x), x).backward();
  for (const auto& item : parameters) {
    ASSERT_TRUE(item.value().grad().defined()) << item.key();
    EXPECT_GT(item.value().grad().abs().sum().item<double>(), 0) << item.key();
  }
  SpiralAutoencoder spiral(simple, buildMeshOperators(presetHierarchy(), simple));
  const double ratio = static_cast<double>(parameterCount(*network)) / static_cast<double>(parameterCount(*spiral));
  EXPECT_GT(ratio, 0.6);
  EXPECT_LT(ratio, 1.2);
}

TEST(SpiralAutoencoder, ArchitectureTextKeepsTheConvolutionAndOldTextsReadAsSpiral) {
  Architecture coma = Architecture::fromPreset("coma", 8);
  coma.chebOrder = 4;
  const Architecture back = Architecture::fromText(coma.toText());
  EXPECT_EQ(back.convolution, "cheb");
  EXPECT_EQ(back.chebOrder, 4);
  std::string old = Architecture::fromPreset("simple", 8).toText();
  old = old.substr(0, old.find("convolution = "));
  EXPECT_EQ(Architecture::fromText(old).convolution, "spiral");
  Architecture wrong = coma;
  wrong.convolution = "spectral";
  EXPECT_THROW(wrong.validate(), std::invalid_argument);
  EXPECT_THROW(Architecture::fromText(wrong.toText()), std::runtime_error);
}

TEST(SpiralAutoencoder, SameSeedGivesTheSameWeightsAndOutputs) {
  const TinySetup setup;
  torch::manual_seed(42);
  SpiralAutoencoder a(setup.architecture, setup.operators);
  torch::manual_seed(42);
  SpiralAutoencoder b(setup.architecture, setup.operators);
  torch::manual_seed(43);
  SpiralAutoencoder c(setup.architecture, setup.operators);
  const auto pa = a->named_parameters(), pb = b->named_parameters(), pc = c->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& item : pa) EXPECT_TRUE(torch::equal(item.value(), pb[item.key()])) << item.key();
  EXPECT_FALSE(torch::equal(pa["decoder.output.linear.weight"], pc["decoder.output.linear.weight"]));
  const torch::Tensor x = torch::randn({3, setup.operators.vertexCounts[0], 3});
  EXPECT_TRUE(torch::equal(a->forward(x), b->forward(x)));
  EXPECT_TRUE(torch::equal(a->forward(x), a->forward(x)));
}

TEST(SpiralAutoencoder, SavedWeightsDecodeBitIdentically) {
  const TinySetup setup;
  torch::manual_seed(5);
  SpiralAutoencoder original(setup.architecture, setup.operators);
  std::stringstream stream;
  torch::save(original, stream);
  torch::manual_seed(6);
  SpiralAutoencoder restored(setup.architecture, setup.operators);
  torch::load(restored, stream);
  const torch::Tensor z = torch::randn({4, setup.architecture.latentSize});
  c10::InferenceMode inference;
  EXPECT_TRUE(torch::equal(original->decode(z), restored->decode(z)));
}

TEST(SampleGroups, CutARangeIntoTheFewestNearEqualContiguousGroups) {
  using Groups = std::vector<std::pair<int64_t, int64_t>>;
  EXPECT_EQ(sampleGroups(3, 19, 10), (Groups{{3, 11}, {11, 19}}));
  EXPECT_EQ(sampleGroups(0, 16, 4), (Groups{{0, 4}, {4, 8}, {8, 12}, {12, 16}}));
  EXPECT_EQ(sampleGroups(0, 7, 3), (Groups{{0, 2}, {2, 4}, {4, 7}}));
  EXPECT_EQ(sampleGroups(5, 9, 100), (Groups{{5, 9}}));
  EXPECT_TRUE(sampleGroups(4, 4, 3).empty());
}

// The backward kernels share a group's samples among the threads: a mesh too large for two samples in the
// group budget (65,538 vertices at 16 channels: 4.2 MB a sample) still gets a sample per thread in a step's
// group, while a decode's groups, which run one per thread, hold one such mesh each.
TEST(SpiralAutoencoder, StepGroupsHoldASamplePerThreadEvenForLargeMeshesAndDecodeGroupsOneMesh) {
  const Architecture architecture = Architecture::fromPreset("simple", 8);
  const MeshHierarchy hierarchy = buildMeshHierarchy(unitSphere(7), architecture.factors);
  SpiralAutoencoder network(architecture, buildMeshOperators(hierarchy, architecture));
  ASSERT_EQ(network->vertexCount(), 65538);
  for (const int threads : {1, 2, 3}) {
    const ScopedThreadCount scope(threads);
    EXPECT_EQ(network->samplesPerGroup(), threads);
    EXPECT_EQ(network->samplesPerDecodeGroup(), 1);
  }
}

TEST(SpiralAutoencoder, ABatchDecodedInGroupsOnTwoThreadsMatchesTheWholeBatchAndEachCodeAlone) {
  const TinySetup setup;
  torch::manual_seed(9);
  SpiralAutoencoder network(setup.architecture, setup.operators);
  const int64_t group = network->samplesPerDecodeGroup();
  ASSERT_GE(group, 1);
  const torch::Tensor z = torch::randn({2 * group + 3, setup.architecture.latentSize});
  torch::Tensor whole;
  {
    torch::NoGradGuard noGrad;
    whole = network->decoder()->forward(z);
  }
  const int threadsBefore = at::get_num_threads();
  at::set_num_threads(2);
  c10::InferenceMode inference;
  const torch::Tensor grouped = network->decode(z);
  at::set_num_threads(threadsBefore);
  ASSERT_EQ(sizesOf(grouped), sizesOf(whole));
  EXPECT_TRUE(torch::allclose(grouped, whole, 1e-5, 1e-6));
  for (int64_t row : {int64_t{0}, group, 2 * group + 2}) {
    EXPECT_TRUE(torch::allclose(grouped[row], network->decode(z.slice(0, row, row + 1))[0], 1e-5, 1e-6)) << row;
  }
}

TEST(SpiralAutoencoder, GroupGradientsWeightedByTheirShareSumToTheBatchGradient) {
  const TinySetup setup;
  torch::manual_seed(10);
  SpiralAutoencoder network(setup.architecture, setup.operators);
  const int64_t batch = 8;
  const torch::Tensor x = torch::randn({batch, setup.operators.vertexCounts[0], 3});
  torch::l1_loss(network->forward(x), x).backward();
  std::vector<torch::Tensor> whole;
  for (const torch::Tensor& parameter : network->parameters()) whole.push_back(parameter.grad().clone());
  network->zero_grad();
  for (const auto& [begin, end] : sampleGroups(0, batch, 3)) {
    const torch::Tensor part = x.slice(0, begin, end);
    (torch::l1_loss(network->forward(part), part) * (static_cast<double>(end - begin) / batch)).backward();
  }
  const std::vector<torch::Tensor> parameters = network->parameters();
  for (size_t i = 0; i < parameters.size(); ++i) {
    EXPECT_TRUE(torch::allclose(parameters[i].grad(), whole[i], 1e-4, 1e-6)) << i;
  }
}

TEST(SpiralAutoencoder, RejectsOperatorsOfAnotherArchitectureAndWrongInputs) {
  const TinySetup setup;
  EXPECT_THROW(SpiralAutoencoder(Architecture::fromPreset("simple", 16), setup.operators),
               std::invalid_argument);
  SpiralAutoencoder network(setup.architecture, setup.operators);
  EXPECT_THROW(network->encode(torch::zeros({1, setup.operators.vertexCounts[0] + 1, 3})),
               std::invalid_argument);
  EXPECT_THROW(network->decode(torch::zeros({1, setup.architecture.latentSize + 1})), std::invalid_argument);
}

}  // namespace
}  // namespace n3dmm
