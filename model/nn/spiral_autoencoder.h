#pragma once
// The Neural 3D Morphable Model: a spiral-convolution mesh encoder and decoder over a mesh hierarchy.
#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "model/nn/architecture.h"
#include "model/nn/cheb_conv.h"
#include "model/nn/mesh_operators.h"
#include "model/nn/vertex_locality.h"
#include "model/nn/mesh_pooling.h"
#include "model/nn/spiral_conv.h"

namespace n3dmm {

// Per level, int64 [B, V_i * L_i]: one spiral ordering per sample in place of the fixed ones (the ordering
// ablations; see SpiralOrderSampler). Empty: the fixed orderings. Spiral networks only.
using SampleSpirals = std::vector<torch::Tensor>;

// The convolutions are spiral or Chebyshev as the architecture says; the skeleton is the same.
// x [B, V_0, 3] -> [B, outputSize]: per level 0..L-1 a spiral convolution (ELU) with encoderFilters[i]
// channels and a down-sampling, then a Linear from the coarsest level's features. The autoencoder uses
// outputSize = latent size; a GAN critic uses 1.
class SpiralEncoderImpl : public torch::nn::Module {
 public:
  // Throws std::invalid_argument when the architecture and the operators disagree on the levels.
  // templateOrder: the operators as buildMeshOperators gives them; the module runs on them renumbered.
  // minibatchGroup > 0 (a GAN's critic): the linear layer also reads one more feature per sample, Karras et
  // al.'s minibatch standard deviation: the mean over the coarsest features of their standard deviation
  // across the sample's group of minibatchGroup consecutive samples of the batch (the last group may be
  // smaller), so that the critic can tell a batch of meshes too alike to be the data's. inputChannels: 3 per
  // mesh; a packing critic reads several meshes' coordinates side by side (3 per mesh).
  SpiralEncoderImpl(const Architecture& architecture, const MeshOperators& templateOrder, int64_t outputSize,
                    int64_t minibatchGroup = 0, int64_t inputChannels = 3);
  torch::Tensor forward(const torch::Tensor& x, const SampleSpirals& spirals = {});

 private:
  std::vector<LevelNumbering> numbering_;  // each level's, which the module runs on (vertex_locality.h)
  torch::nn::ModuleList convs_, downs_;
  torch::nn::Linear output_{nullptr};
  int64_t inputVertices_, inputChannels_, coarseFeatures_, minibatchGroup_;
};
TORCH_MODULE(SpiralEncoder);

// [B, F] features -> [B, 1]: for each group of `group` consecutive rows, the mean over the F columns of their
// standard deviation across the group's rows (biased, +1e-8 under the root), repeated for each row.
torch::Tensor minibatchDeviation(const torch::Tensor& features, int64_t group);

// z [B, latent] -> [B, V_0, 3]: a Linear to the coarsest level with decoderFilters[0] channels, then per
// level (coarse to fine) an up-sampling and a spiral convolution (ELU) with decoderFilters[i+1] channels,
// then a spiral convolution to 3 channels without activation.
class SpiralDecoderImpl : public torch::nn::Module {
 public:
  SpiralDecoderImpl(const Architecture& architecture, const MeshOperators& templateOrder);
  torch::Tensor forward(const torch::Tensor& z, const SampleSpirals& spirals = {});

 private:
  std::vector<LevelNumbering> numbering_;  // each level's, which the module runs on (vertex_locality.h)
  torch::nn::Linear input_{nullptr};
  torch::nn::ModuleList ups_, convs_;
  std::shared_ptr<torch::nn::Module> output_;  // SpiralConv or ChebConv
  int64_t latentSize_, coarseVertices_, coarseChannels_;
  bool dummyVertex_;
};
TORCH_MODULE(SpiralDecoder);

// Encoder and decoder on normalised vertex positions (per vertex and axis: minus the mean, over the std).
class SpiralAutoencoderImpl : public torch::nn::Module {
 public:
  SpiralAutoencoderImpl(const Architecture& architecture, const MeshOperators& operators);

  torch::Tensor encode(const torch::Tensor& x) { return encoder_->forward(x); }  // [B, V, 3] -> [B, d]
  // [B, d] -> [B, V, 3]. Without autograd, in groups of samples spread over the threads (see the .cpp).
  torch::Tensor decode(const torch::Tensor& z);
  torch::Tensor forward(const torch::Tensor& x) { return decode(encode(x)); }
  // Training with per-sample orderings: the same sample's orderings in the encoder and the decoder.
  torch::Tensor forward(const torch::Tensor& x, const SampleSpirals& spirals) {
    return decoder_->forward(encoder_->forward(x, spirals), spirals);
  }

  const Architecture& architecture() const { return architecture_; }
  int64_t vertexCount() const { return vertexCount_; }
  // How many samples go through together for speed: their widest activations stay below a few MB, and
  // a training step's group holds at least a sample per thread. The trainers' steps work in groups of at
  // most samplesPerGroup(); decoding without autograd, whose groups run one per thread, in groups of at most
  // samplesPerDecodeGroup().
  int64_t samplesPerGroup() const;
  int64_t samplesPerDecodeGroup() const;
  SpiralEncoder& encoder() { return encoder_; }
  SpiralDecoder& decoder() { return decoder_; }

 private:
  Architecture architecture_;
  int64_t vertexCount_;
  SpiralEncoder encoder_{nullptr};
  SpiralDecoder decoder_{nullptr};
};
TORCH_MODULE(SpiralAutoencoder);

// [begin, end) cut into the fewest near-equal ranges of at most perGroup samples (see samplesPerGroup).
std::vector<std::pair<int64_t, int64_t>> sampleGroups(int64_t begin, int64_t end, int64_t perGroup);

// Learnable scalars of a module and its submodules (buffers excluded).
int64_t parameterCount(const torch::nn::Module& module);

}  // namespace n3dmm
