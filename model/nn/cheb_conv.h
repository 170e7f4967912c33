#pragma once
// Spectral Chebyshev graph convolution (Defferrard et al.), the operator of COMA (Ranjan et al. 2018):
// the baseline the paper's spiral convolution is compared with.
#include <torch/torch.h>

#include <cstdint>
#include <utility>

#include "model/geometry/mesh.h"

namespace n3dmm {

// The mesh graph's scaled Laplacian 2 L / lmax - I with L = I - D^-1/2 A D^-1/2 and lmax = 2 (COMA's
// choice), that is -D^-1/2 A D^-1/2 over the triangle edges, in compressed rows. It is symmetric, which
// the convolution's backward relies on.
struct ScaledLaplacian {
  int64_t vertexCount = 0;
  torch::Tensor rowStart;  // int64 [V + 1]
  torch::Tensor columns;   // int64 [E]
  torch::Tensor values;    // float [E]
};
ScaledLaplacian scaledLaplacian(const Mesh& mesh);

// The layer's sizes and structure, in the PyTorch C++ frontend's style:
// ChebConvOptions(16, 32, laplacian).order(6).elu(false).
struct ChebConvOptions {
  ChebConvOptions(int64_t inChannels, int64_t outChannels, ScaledLaplacian laplacian)
      : inChannels_(inChannels), outChannels_(outChannels), laplacian_(std::move(laplacian)) {}
  TORCH_ARG(int64_t, inChannels);
  TORCH_ARG(int64_t, outChannels);
  TORCH_ARG(ScaledLaplacian, laplacian);
  TORCH_ARG(int64_t, order) = 6;  // K, the number of Chebyshev terms (COMA's choice)
  TORCH_ARG(bool, elu) = true;    // ELU after the linear map (all but a network's last layer)
};

// x [B, V, Cin] -> [B, V, Cout]: sum over k < K of T_k(L~) x W_k + b, T_0 = I, T_1 = L~,
// T_k = 2 L~ T_{k-1} - T_{k-2}, then optionally ELU. The K terms are concatenated per vertex (term
// major, channel minor) and go through one Linear(K * Cin, Cout). Differentiable to any order: the
// Laplacian product's adjoint is itself.
class ChebConvImpl : public torch::nn::Module {
 public:
  // Throws std::invalid_argument for non-positive sizes or a Laplacian of another vertex count.
  explicit ChebConvImpl(const ChebConvOptions& options);

  torch::Tensor forward(const torch::Tensor& x);

  int64_t inChannels() const { return inChannels_; }
  int64_t outChannels() const { return outChannels_; }
  int64_t order() const { return order_; }
  torch::nn::Linear& linear() { return linear_; }

 private:
  int64_t inChannels_, outChannels_, order_;
  bool elu_;
  ScaledLaplacian laplacian_;  // the mesh's structure, held by value like the spirals
  torch::nn::Linear linear_{nullptr};
};
TORCH_MODULE(ChebConv);

}  // namespace n3dmm
