#pragma once
// The kernels' matrix products on the calling thread, through oneDNN's sgemm: its JIT kernels suit the
// CPU they run on (AVX-512 where there is one) and the layers' small blocks, where OpenBLAS's generic
// driver (and any core type OPENBLAS_CORETYPE pins) runs at half the speed or less.
#include <torch/torch.h>

#include <string>

namespace n3dmm {

// out = a b + beta out for 2-D a [M, K], b [K, N] and out [M, N] (beta 0: out's old values are ignored,
// NaNs included). a and b may be transposed views; out must have unit column stride. Float32 goes to
// oneDNN on the calling thread (the callers parallelise over blocks themselves); other types and
// layouts go to torch.
void multiplyInto(const torch::Tensor& out, const torch::Tensor& a, const torch::Tensor& b, float beta = 0.0F);

// out = a b + bias (bias [N], broadcast over the rows).
void multiplyAddBias(const torch::Tensor& out, const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& bias);

// The instruction set oneDNN's kernels use on this CPU ("oneDNN AVX-512 + BF16", "oneDNN AVX2", ...), for
// benchmark headers; DNNL_MAX_CPU_ISA lowers it.
std::string productKernelsName();

}  // namespace n3dmm
