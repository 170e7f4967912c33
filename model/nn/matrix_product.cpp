#include "model/nn/matrix_product.h"

#include <oneapi/dnnl/dnnl.h>
#include <omp.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace n3dmm {
namespace {

// How oneDNN reads a row-major matrix of `rows` x `columns` stored as `t`: 'N' with its row stride, or 'T'
// (the transpose is row-major) with its column stride. False when neither dimension is unit-stride.
bool rowMajorLayout(const torch::Tensor& t, char& transposed, int64_t& leading) {
  const int64_t rows = t.size(0), columns = t.size(1);
  if (t.stride(1) == 1 || columns == 1) {
    transposed = 'N';
    leading = rows == 1 ? std::max<int64_t>(1, columns) : t.stride(0);
    return leading >= std::max<int64_t>(1, columns);
  }
  if (t.stride(0) == 1 || rows == 1) {
    transposed = 'T';
    leading = columns == 1 ? std::max<int64_t>(1, rows) : t.stride(1);
    return leading >= std::max<int64_t>(1, rows);
  }
  return false;
}

// oneDNN runs a call outside a parallel region on every OpenMP thread; the kernels' products belong to
// one thread each, and results must not depend on the thread count.
class SingleThreadedCall {
 public:
  SingleThreadedCall() : previous_(omp_in_parallel() ? 0 : omp_get_max_threads()) {
    if (previous_ > 1) omp_set_num_threads(1);
  }
  ~SingleThreadedCall() {
    if (previous_ > 1) omp_set_num_threads(previous_);
  }
  SingleThreadedCall(const SingleThreadedCall&) = delete;
  SingleThreadedCall& operator=(const SingleThreadedCall&) = delete;

 private:
  int previous_;
};

void checkShapes(const torch::Tensor& out, const torch::Tensor& a, const torch::Tensor& b) {
  if (a.dim() != 2 || b.dim() != 2 || out.dim() != 2 || a.size(1) != b.size(0) || out.size(0) != a.size(0) ||
      out.size(1) != b.size(1)) {
    throw std::invalid_argument("matrix product: expected [M, K] x [K, N] -> [M, N], got " + c10::str(a.sizes()) +
                                " x " + c10::str(b.sizes()) + " -> " + c10::str(out.sizes()));
  }
}

}  // namespace

void multiplyInto(const torch::Tensor& out, const torch::Tensor& a, const torch::Tensor& b, float beta) {
  checkShapes(out, a, b);
  const int64_t rows = a.size(0), inner = a.size(1), columns = b.size(1);
  char transposeA = 'N', transposeB = 'N';
  int64_t leadingA = 0, leadingB = 0;
  const bool oneDnnLayout = a.scalar_type() == torch::kFloat32 && b.scalar_type() == torch::kFloat32 &&
                            out.scalar_type() == torch::kFloat32 && (out.stride(1) == 1 || columns == 1) &&
                            rowMajorLayout(a, transposeA, leadingA) && rowMajorLayout(b, transposeB, leadingB);
  if (!oneDnnLayout || rows == 0 || columns == 0 || inner == 0) {
    // torch ignores the old values when beta is 0, NaNs included, as oneDNN does.
    torch::Tensor target = out;
    target.addmm_(a, b, beta);
    return;
  }
  const int64_t leadingOut = rows == 1 ? std::max<int64_t>(1, columns) : out.stride(0);
  const SingleThreadedCall singleThreaded;
  const dnnl_status_t status =
      dnnl_sgemm(transposeA, transposeB, rows, columns, inner, 1.0F, a.data_ptr<float>(), leadingA,
                 b.data_ptr<float>(), leadingB, beta, out.data_ptr<float>(), leadingOut);
  if (status != dnnl_success) {
    throw std::runtime_error("matrix product: oneDNN's sgemm failed (status " + std::to_string(status) + ") on " +
                             c10::str(a.sizes()) + " x " + c10::str(b.sizes()));
  }
}

void multiplyAddBias(const torch::Tensor& out, const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& bias) {
  out.copy_(bias.expand_as(out));
  multiplyInto(out, a, b, 1.0F);
}

std::string productKernelsName() {
  switch (dnnl_get_effective_cpu_isa()) {
    case dnnl_cpu_isa_sse41:
      return "oneDNN SSE4.1";
    case dnnl_cpu_isa_avx:
      return "oneDNN AVX";
    case dnnl_cpu_isa_avx2:
      return "oneDNN AVX2";
    case dnnl_cpu_isa_avx2_vnni:
      return "oneDNN AVX2 + VNNI";
    case dnnl_cpu_isa_avx512_core:
      return "oneDNN AVX-512";
    case dnnl_cpu_isa_avx512_core_vnni:
      return "oneDNN AVX-512 + VNNI";
    case dnnl_cpu_isa_avx512_core_bf16:
      return "oneDNN AVX-512 + BF16";
    case dnnl_cpu_isa_avx512_core_amx:
      return "oneDNN AVX-512 + AMX";
    default:
      return "oneDNN";
  }
}

}  // namespace n3dmm
