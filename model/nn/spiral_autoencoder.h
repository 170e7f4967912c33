#pragma once
// The Neural 3D Morphable Model: a spiral-convolution mesh encoder and decoder over a mesh hierarchy.
#include <torch/torch.h>

#include <cstdint>

#include "model/nn/architecture.h"
#include "model/nn/mesh_operators.h"
#include "model/nn/mesh_pooling.h"
#include "model/nn/spiral_conv.h"

namespace n3dmm {

// x [B, V_0, 3] -> [B, outputSize]: per level 0..L-1 a spiral convolution (ELU) with encoderFilters[i]
// channels and a down-sampling, then a Linear from the coarsest level's features. The autoencoder uses
// outputSize = latent size; a GAN critic uses 1.
class SpiralEncoderImpl : public torch::nn::Module {
 public:
  // Throws std::invalid_argument when the architecture and the operators disagree on the levels.
  SpiralEncoderImpl(const Architecture& architecture, const MeshOperators& operators, int64_t outputSize);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::ModuleList convs_, downs_;
  torch::nn::Linear output_{nullptr};
  int64_t inputVertices_, coarseFeatures_;
};
TORCH_MODULE(SpiralEncoder);

// z [B, latent] -> [B, V_0, 3]: a Linear to the coarsest level with decoderFilters[0] channels, then per
// level (coarse to fine) an up-sampling and a spiral convolution (ELU) with decoderFilters[i+1] channels,
// then a spiral convolution to 3 channels without activation.
class SpiralDecoderImpl : public torch::nn::Module {
 public:
  SpiralDecoderImpl(const Architecture& architecture, const MeshOperators& operators);
  torch::Tensor forward(const torch::Tensor& z);

 private:
  torch::nn::Linear input_{nullptr};
  torch::nn::ModuleList ups_, convs_;
  SpiralConv output_{nullptr};
  int64_t latentSize_, coarseVertices_, coarseChannels_;
};
TORCH_MODULE(SpiralDecoder);

// Encoder and decoder on normalised vertex positions (per vertex and axis: minus the mean, over the std).
class SpiralAutoencoderImpl : public torch::nn::Module {
 public:
  SpiralAutoencoderImpl(const Architecture& architecture, const MeshOperators& operators);

  torch::Tensor encode(const torch::Tensor& x) { return encoder_->forward(x); }  // [B, V, 3] -> [B, d]
  torch::Tensor decode(const torch::Tensor& z) { return decoder_->forward(z); }  // [B, d] -> [B, V, 3]
  torch::Tensor forward(const torch::Tensor& x) { return decode(encode(x)); }

  const Architecture& architecture() const { return architecture_; }
  int64_t vertexCount() const { return vertexCount_; }
  SpiralEncoder& encoder() { return encoder_; }
  SpiralDecoder& decoder() { return decoder_; }

 private:
  Architecture architecture_;
  int64_t vertexCount_;
  SpiralEncoder encoder_{nullptr};
  SpiralDecoder decoder_{nullptr};
};
TORCH_MODULE(SpiralAutoencoder);

// Learnable scalars of a module and its submodules (buffers excluded).
int64_t parameterCount(const torch::nn::Module& module);

}  // namespace n3dmm
