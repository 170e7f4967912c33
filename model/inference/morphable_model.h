#pragma once
// A trained model ready to use: the network rebuilt from a checkpoint, encoding and decoding in data
// units (millimetres for the default data), with the PCA baseline beside it. The CLI and the explorer
// both work through this class.
#include <filesystem>
#include <vector>

#include "model/nn/spiral_autoencoder.h"
#include "model/format/checkpoint.h"

namespace n3dmm {

// The PCA baseline on meshes in data units: positions (count * V * 3) normalised and projected onto the
// components; codes (count * k, k <= the component count) back to positions in data units.
std::vector<float> pcaEncodeMeshes(const PcaModel& pca, const Normalisation& normalisation, const float* positions,
                                   size_t count);
std::vector<float> pcaDecodeCodes(const PcaModel& pca, const Normalisation& normalisation, const float* codes,
                                  size_t count);

class MorphableModel {
 public:
  // Rebuilds the autoencoder from the checkpoint's hierarchy, spirals, architecture and weights. Throws
  // std::runtime_error when the checkpoint holds no autoencoder or its weights do not fit the architecture.
  explicit MorphableModel(Checkpoint checkpoint);
  static MorphableModel load(const std::filesystem::path& path);

  const Checkpoint& checkpoint() const { return checkpoint_; }
  const Architecture& architecture() const { return checkpoint_.autoencoder->architecture; }
  size_t vertexCount() const { return checkpoint_.templateMesh.vertexCount(); }
  int latentSize() const { return architecture().latentSize; }
  SpiralAutoencoder& network() { return network_; }

  // positions: count * V * 3 in data units -> count * latentSize codes.
  std::vector<float> encode(const float* positions, size_t count);
  // codes: count * latentSize -> count * V * 3 in data units.
  std::vector<float> decode(const float* codes, size_t count);
  // The PCA baseline (the checkpoint's basis with latentSize components); throws when it has none.
  std::vector<float> pcaEncode(const float* positions, size_t count) const;
  std::vector<float> pcaDecode(const float* codes, size_t count) const;

 private:
  Checkpoint checkpoint_;
  SpiralAutoencoder network_{nullptr};
};

// Copies named tensors into a module's parameters; every parameter must be given with its exact shape.
// Throws std::runtime_error naming the first missing, unexpected or mis-shaped tensor.
void loadParameters(torch::nn::Module& module, const NamedTensors& weights, const std::string& sourceName);

}  // namespace n3dmm
