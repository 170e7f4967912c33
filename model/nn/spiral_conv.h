#pragma once
// Spiral convolution (Neural 3D Morphable Models, section 3.1): one linear map of each vertex's spiral.
#include <torch/torch.h>

#include <cstdint>
#include <utility>

namespace n3dmm {

// The layer's sizes and structure, in the PyTorch C++ frontend's style:
// SpiralConvOptions(16, 32, spiral, vertexCount, spiralLength).elu(false).
struct SpiralConvOptions {
  // spiral: int64 [V * L] as in MeshOperators::spirals.
  SpiralConvOptions(int64_t inChannels, int64_t outChannels, torch::Tensor spiral, int64_t vertexCount,
                    int64_t spiralLength)
      : inChannels_(inChannels),
        outChannels_(outChannels),
        spiral_(std::move(spiral)),
        vertexCount_(vertexCount),
        spiralLength_(spiralLength) {}
  TORCH_ARG(int64_t, inChannels);
  TORCH_ARG(int64_t, outChannels);
  TORCH_ARG(torch::Tensor, spiral);
  TORCH_ARG(int64_t, vertexCount);
  TORCH_ARG(int64_t, spiralLength);
  TORCH_ARG(bool, elu) = true;  // ELU after the linear map (all but a network's last layer)
};

// x [B, V, Cin] -> [B, V, Cout]: every vertex's L spiral neighbours' features, concatenated in spiral
// order (index V reads the zero dummy vertex), go through one Linear(L * Cin, Cout), then optionally ELU.
// The kernels gather and multiply cache-sized blocks of vertices (the [B, V, L * Cin] matrix is never
// formed) on torch's intra-op threads, float or double, CPU only. Gradients of any order: under
// create_graph (gradient penalties) backward switches to differentiable torch operations.
class SpiralConvImpl : public torch::nn::Module {
 public:
  explicit SpiralConvImpl(const SpiralConvOptions& options);

  // sampleSpirals: optional int64 [B, V * L], one ordering per sample in place of the fixed one (the
  // ordering ablations draw them from SpiralAlternatives); the caller vouches for its index range.
  // paddingFeatures: optional [B, Cin], what the padding slots read instead of zeros (imported reference
  // models, see Architecture::decoderDummyVertex); not with sampleSpirals.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& sampleSpirals = {},
                        const torch::Tensor& paddingFeatures = {});

  int64_t inChannels() const { return inChannels_; }
  int64_t outChannels() const { return outChannels_; }
  int64_t vertexCount() const { return vertexCount_; }
  int64_t spiralLength() const { return spiralLength_; }
  // weight [Cout, L * Cin] (spiral slot major, channel minor) and bias [Cout].
  torch::nn::Linear& linear() { return linear_; }

 private:
  int64_t inChannels_, outChannels_, vertexCount_, spiralLength_;
  bool elu_;
  // Held by value, not as a buffer: the mesh's structure, rebuilt from the hierarchy, must keep its int64
  // type through module.to(dtype) and cannot be replaced by a state dict (the kernels trust its range).
  torch::Tensor spiral_;
  torch::nn::Linear linear_{nullptr};
};
TORCH_MODULE(SpiralConv);

}  // namespace n3dmm
