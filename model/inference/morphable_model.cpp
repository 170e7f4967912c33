#include "model/inference/morphable_model.h"

#include <set>
#include <sstream>
#include <stdexcept>

#include "model/nn/mesh_operators.h"

namespace n3dmm {
namespace {

constexpr int64_t kBatch = 64;

std::string shapeText(const torch::Tensor& t) {
  std::ostringstream out;
  out << t.sizes();
  return out.str();
}

const PcaModel& pcaOf(const Checkpoint& checkpoint) {
  if (!checkpoint.pca) throw std::runtime_error("this model file holds no PCA baseline");
  return *checkpoint.pca;
}

}  // namespace

void loadParameters(torch::nn::Module& module, const NamedTensors& weights, const std::string& sourceName) {
  torch::NoGradGuard noGrad;
  auto parameters = module.named_parameters();
  std::set<std::string> given;
  for (const auto& [name, value] : weights) {
    torch::Tensor* target = parameters.find(name);
    if (!target) continue;  // buffers and other parts' tensors are not parameters of this module
    if (target->sizes() != value.sizes()) {
      throw std::runtime_error(sourceName + ": weight '" + name + "' has shape " + shapeText(value) +
                               ", the architecture expects " + shapeText(*target));
    }
    target->copy_(value);
    given.insert(name);
  }
  for (const auto& item : parameters) {
    if (!given.count(item.key())) {
      throw std::runtime_error(sourceName + ": weight '" + item.key() + "' is missing");
    }
  }
}

MorphableModel::MorphableModel(Checkpoint checkpoint) : checkpoint_(std::move(checkpoint)) {
  if (!checkpoint_.autoencoder) throw std::runtime_error("this model file holds no autoencoder");
  const MeshOperators operators = buildMeshOperators(checkpoint_.hierarchy, checkpoint_.spirals);
  network_ = SpiralAutoencoder(checkpoint_.autoencoder->architecture, operators);
  loadParameters(*network_, checkpoint_.autoencoder->weights, "model");
  network_->eval();
}

MorphableModel MorphableModel::load(const std::filesystem::path& path) {
  try {
    return MorphableModel(loadCheckpoint(path));
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    if (message.rfind(path.string(), 0) == 0) throw;
    throw std::runtime_error(path.string() + ": " + message);
  }
}

std::vector<float> MorphableModel::encode(const float* positions, size_t count) {
  c10::InferenceMode inference;
  const auto v = static_cast<int64_t>(vertexCount());
  std::vector<float> normalised(positions, positions + count * vertexCount() * 3);
  checkpoint_.normalisation.normalise(normalised.data(), count);
  const torch::Tensor input = torch::from_blob(normalised.data(), {static_cast<int64_t>(count), v, 3});
  std::vector<float> codes(count * static_cast<size_t>(latentSize()));
  for (int64_t begin = 0; begin < static_cast<int64_t>(count); begin += kBatch) {
    const int64_t end = std::min(static_cast<int64_t>(count), begin + kBatch);
    const torch::Tensor z = network_->encode(input.slice(0, begin, end)).contiguous();
    std::copy_n(z.data_ptr<float>(), z.numel(), codes.begin() + begin * latentSize());
  }
  return codes;
}

std::vector<float> MorphableModel::decode(const float* codes, size_t count) {
  c10::InferenceMode inference;
  const torch::Tensor z = torch::from_blob(const_cast<float*>(codes), {static_cast<int64_t>(count), latentSize()});
  std::vector<float> positions(count * vertexCount() * 3);
  for (int64_t begin = 0; begin < static_cast<int64_t>(count); begin += kBatch) {
    const int64_t end = std::min(static_cast<int64_t>(count), begin + kBatch);
    const torch::Tensor x = network_->decode(z.slice(0, begin, end)).contiguous();
    std::copy_n(x.data_ptr<float>(), x.numel(), positions.begin() + begin * static_cast<int64_t>(vertexCount()) * 3);
  }
  checkpoint_.normalisation.denormalise(positions.data(), count);
  return positions;
}

std::vector<float> MorphableModel::pcaEncode(const float* positions, size_t count) const {
  return pcaEncodeMeshes(pcaOf(checkpoint_), checkpoint_.normalisation, positions, count);
}

std::vector<float> MorphableModel::pcaDecode(const float* codes, size_t count) const {
  return pcaDecodeCodes(pcaOf(checkpoint_), checkpoint_.normalisation, codes, count);
}

std::vector<float> pcaEncodeMeshes(const PcaModel& pca, const Normalisation& normalisation, const float* positions,
                                   size_t count) {
  c10::InferenceMode inference;
  std::vector<float> normalised(positions, positions + count * static_cast<size_t>(pca.dimension()));
  normalisation.normalise(normalised.data(), count);
  const torch::Tensor z =
      pca.encode(torch::from_blob(normalised.data(), {static_cast<int64_t>(count), pca.dimension()})).contiguous();
  return std::vector<float>(z.data_ptr<float>(), z.data_ptr<float>() + z.numel());
}

std::vector<float> pcaDecodeCodes(const PcaModel& pca, const Normalisation& normalisation, const float* codes,
                                  size_t count) {
  c10::InferenceMode inference;
  const torch::Tensor x =
      pca.decode(torch::from_blob(const_cast<float*>(codes), {static_cast<int64_t>(count), pca.componentCount()}))
          .contiguous();
  std::vector<float> positions(x.data_ptr<float>(), x.data_ptr<float>() + x.numel());
  normalisation.denormalise(positions.data(), count);
  return positions;
}

}  // namespace n3dmm
