#include "model/inference/mesh_generator.h"

#include <stdexcept>

#include "model/nn/mesh_operators.h"
#include "model/latent/latent_sampling.h"
#include "model/inference/morphable_model.h"

namespace n3dmm {
namespace {

constexpr int64_t kBatch = 64;

}  // namespace

NamedTensors withoutPrefix(const NamedTensors& weights, const std::string& prefix) {
  NamedTensors out;
  for (const auto& [name, value] : weights) {
    if (name.rfind(prefix, 0) == 0) out.emplace_back(name.substr(prefix.size()), value);
  }
  return out;
}

MeshGenerator::MeshGenerator(const Checkpoint& checkpoint) {
  if (!checkpoint.generator)
    throw std::runtime_error("this model file holds no generator (train one with train-gan)");
  const GeneratorPart& part = *checkpoint.generator;
  if (part.prior.kind != "normal") {
    throw std::runtime_error("generator prior: expected kind 'normal', got '" + part.prior.kind + "'");
  }
  architecture_ = part.architecture;
  prior_.kind = part.prior.kind;
  prior_.mean = part.prior.mean.detach().to(torch::kCPU, torch::kFloat64);
  prior_.scale = part.prior.scale.detach().to(torch::kCPU, torch::kFloat64);
  normalisation_ = checkpoint.normalisation;
  vertexCount_ = static_cast<int64_t>(checkpoint.templateMesh.vertexCount());
  const MeshOperators operators = buildMeshOperators(checkpoint.hierarchy, checkpoint.spirals);
  network_ = SpiralDecoder(architecture_, operators);
  loadParameters(*network_, withoutPrefix(part.weights, kGeneratorPrefix), "generator");
  network_->eval();
}

std::vector<float> MeshGenerator::decode(const torch::Tensor& codes) {
  if (codes.dim() != 2 || codes.size(1) != latentSize()) {
    throw std::invalid_argument("generator codes: expected shape (N, " + std::to_string(latentSize()) + ")");
  }
  c10::InferenceMode inference;
  const torch::Tensor z = codes.to(torch::kFloat32).contiguous();
  const int64_t count = z.size(0);
  std::vector<float> positions(static_cast<size_t>(count * vertexCount_ * 3));
  for (int64_t begin = 0; begin < count; begin += kBatch) {
    const int64_t end = std::min(count, begin + kBatch);
    const torch::Tensor x = network_->forward(z.slice(0, begin, end)).contiguous();
    std::copy_n(x.data_ptr<float>(), x.numel(), positions.begin() + begin * vertexCount_ * 3);
  }
  normalisation_.denormalise(positions.data(), static_cast<size_t>(count));
  return positions;
}

std::vector<float> MeshGenerator::sample(int64_t count, uint64_t seed, double truncation) {
  const torch::Tensor n = standardNormals(count, latentSize(), seed, truncation);
  return decode(prior_.mean.unsqueeze(0) + n * prior_.scale.unsqueeze(0));
}

}  // namespace n3dmm
