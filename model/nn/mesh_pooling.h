#pragma once
// Mesh pooling between hierarchy levels: down-sampling keeps vertices, up-sampling interpolates them.
#include <torch/torch.h>

#include <cstdint>

namespace n3dmm {

// The index tensors are held by value rather than as buffers: they are the mesh's structure (rebuilt from
// the hierarchy), keep their int64 type through module.to(dtype), and cannot be replaced by a state dict
// (the kernels trust their range, checked here once).

// x [B, V, C] -> [B, R, C] with out[b, r] = x[b, rows[r]]: a differentiable row selection (the down-sampling's
// kernel, its adjoint a scatter), much faster than index_select along dimension 1. rows: int64 [R] in
// 0..V-1, trusted (callers check it once, when they build it).
torch::Tensor selectVertices(const torch::Tensor& x, const torch::Tensor& rows);

// x [B, V_fine, C] -> [B, V_coarse, C]: the kept vertices' features (D is a selection).
class DownSampleImpl : public torch::nn::Module {
 public:
  // int64 [V_coarse] in 0..fineCount-1, as MeshOperators::downIndices; throws std::invalid_argument.
  DownSampleImpl(torch::Tensor keptIndices, int64_t fineCount);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  int64_t fineCount_;
  torch::Tensor kept_;
};
TORCH_MODULE(DownSample);

// x [B, V_coarse, C] -> [B, V_fine, C]: each fine vertex is the weighted sum of its 3 coarse sources
// (barycentric on the nearest coarse triangle; a kept vertex copies its twin with weight 1). The weights
// are a buffer, so they follow module.to(dtype).
class UpSampleImpl : public torch::nn::Module {
 public:
  // int64 [V_fine, 3] in 0..coarseCount-1 and float [V_fine, 3], as MeshOperators::upIndices and upWeights.
  UpSampleImpl(torch::Tensor indices, torch::Tensor weights, int64_t coarseCount);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  int64_t coarseCount_;
  torch::Tensor indices_, weights_;
};
TORCH_MODULE(UpSample);

}  // namespace n3dmm
