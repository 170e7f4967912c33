#pragma once
// A trained GAN generator ready to use: the spiral decoder rebuilt from a checkpoint's generator part,
// drawing codes from its prior and returning meshes in data units.
#include <cstdint>
#include <string>
#include <vector>

#include "model/nn/spiral_autoencoder.h"
#include "model/format/checkpoint.h"

namespace n3dmm {

// The GAN stores both of its networks in GeneratorPart::weights, the generator's names with this prefix and
// the critic's with kCriticPrefix (so a resumed run gets both back).
inline constexpr char kGeneratorPrefix[] = "generator.";
inline constexpr char kCriticPrefix[] = "critic.";

// The tensors whose names start with prefix, with the prefix removed.
NamedTensors withoutPrefix(const NamedTensors& weights, const std::string& prefix);

class MeshGenerator {
 public:
  // Rebuilds the generator from the checkpoint's hierarchy, spirals and generator part. Throws
  // std::runtime_error when the file holds no generator, its prior is not "normal", or its weights do not
  // fit the architecture.
  explicit MeshGenerator(const Checkpoint& checkpoint);

  int latentSize() const { return architecture_.latentSize; }
  size_t vertexCount() const { return static_cast<size_t>(vertexCount_); }

  // codes [count, latentSize] (float) -> count * V * 3 positions in data units, batched, without gradients.
  std::vector<float> decode(const torch::Tensor& codes);
  // count codes from the prior (mean + scale * truncation * n, n from standardNormals(seed)), decoded.
  std::vector<float> sample(int64_t count, uint64_t seed, double truncation = 1.0);

 private:
  Architecture architecture_;
  LatentPrior prior_;
  Normalisation normalisation_;
  int64_t vertexCount_ = 0;
  SpiralDecoder network_{nullptr};
};

}  // namespace n3dmm
