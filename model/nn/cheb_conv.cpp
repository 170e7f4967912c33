#include "model/nn/cheb_conv.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/nn/cpu_parallel.h"
#include "model/nn/matrix_product.h"

namespace n3dmm {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

// glibc maps blocks above 32 MB (its largest mmap threshold) afresh on every allocation.
constexpr int64_t kTermBytesPerGroup = 16 * 1024 * 1024;
// Without a backward to keep them for, a group's terms are read once right after they are written: a group
// that fits the caches (one finest-level sample of the default template, 2.5 MB) decodes a batch at up to
// twice the speed of the training budget's, whose passes wait on memory.
constexpr int64_t kInferenceTermBytesPerGroup = 3 * 1024 * 1024;

// Per-vertex rows of B samples x C channels inside a larger tensor: the Chebyshev terms [V, B, K, C]
// (one term's slice) or a plain [V, B, C] block. Channels are contiguous.
template <typename T>
struct SampleRows {
  T* data = nullptr;
  int64_t vertexStride = 0, sampleStride = 0;
  T* at(int64_t vertex, int64_t sample) const { return data + vertex * vertexStride + sample * sampleStride; }
};

template <typename T>
SampleRows<T> termRows(const torch::Tensor& terms, int64_t k) {  // terms [V, B, K, C]
  return {terms.data_ptr<T>() + k * terms.size(3), terms.stride(0), terms.stride(1)};
}

template <typename T>
SampleRows<T> blockRows(const torch::Tensor& block) {  // block [V, B, C]
  return {block.data_ptr<T>(), block.stride(0), block.stride(1)};
}

// One Laplacian step's arguments: out = scale * L~ in + plus - minus (plus and minus absent when their
// data is null).
template <typename T>
struct LaplacianStepRows {
  const int64_t *rowStart, *columns;
  const float* values;
  int64_t samples, width;
  T scale;
  SampleRows<T> in, plus, minus, out;
};

// Rows [begin, end) of a step; always inlined, so that each caller's instruction set compiles it. The
// arguments are copied to locals: read through the struct, they would be reloaded after every row's store,
// which might alias them. The usual widths (kFixed > 0) sum on the stack, where the compiler keeps the row
// in registers.
template <typename T, int64_t kFixed>
struct LaplacianRows {
  [[gnu::always_inline]] static void run(const LaplacianStepRows<T>& step, int64_t begin, int64_t end) {
    const int64_t width = kFixed > 0 ? kFixed : step.width, samples = step.samples;
    const int64_t* const rowStart = step.rowStart;
    const int64_t* const columns = step.columns;
    const float* const values = step.values;
    const T scale = step.scale;
    const SampleRows<T> in = step.in, plus = step.plus, minus = step.minus, out = step.out;
    T fixedSum[kFixed > 0 ? kFixed : 1];
    T* sum = kFixed > 0 ? fixedSum : threadScratch<T>(0, static_cast<size_t>(width));
    for (int64_t v = begin; v < end; ++v) {
      const int64_t firstEdge = rowStart[v], lastEdge = rowStart[v + 1];
      for (int64_t b = 0; b < samples; ++b) {
        std::fill(sum, sum + width, T(0));
        for (int64_t e = firstEdge; e < lastEdge; ++e) {
          const T* __restrict source = in.at(columns[e], b);
          const T weight = static_cast<T>(values[e]);
          for (int64_t c = 0; c < width; ++c) sum[c] += weight * source[c];
        }
        for (int64_t c = 0; c < width; ++c) sum[c] *= scale;
        if (plus.data) {
          const T* __restrict added = plus.at(v, b);
          for (int64_t c = 0; c < width; ++c) sum[c] += added[c];
        }
        if (minus.data) {
          const T* subtracted = minus.at(v, b);  // may be the target row
          for (int64_t c = 0; c < width; ++c) sum[c] -= subtracted[c];
        }
        T* __restrict target = out.at(v, b);
        for (int64_t c = 0; c < width; ++c) target[c] = sum[c];
      }
    }
  }
};

// out = scale * L~ in + plus - minus, row by row. `minus` may be `out` itself (each row is read before it
// is written); `in` never is, since neighbours' rows are read.
template <typename T>
void laplacianStep(const ScaledLaplacian& laplacian, int64_t samples, int64_t channels, T scale,
                   const SampleRows<T>& in, const SampleRows<T>* plus, const SampleRows<T>* minus,
                   const SampleRows<T>& out) {
  const LaplacianStepRows<T> step{laplacian.rowStart.data_ptr<int64_t>(),
                                  laplacian.columns.data_ptr<int64_t>(),
                                  laplacian.values.data_ptr<float>(),
                                  samples,
                                  channels,
                                  scale,
                                  in,
                                  plus ? *plus : SampleRows<T>{},
                                  minus ? *minus : SampleRows<T>{},
                                  out};
  withChannelCount(channels, [&](auto fixed) {
    constexpr int64_t kFixed = decltype(fixed)::value;
    parallelChunks(laplacian.vertexCount, grainForWork(7 * samples * channels),
                   [&](int64_t begin, int64_t end) { runKernel<LaplacianRows<T, kFixed>>(step, begin, end); });
  });
}

// x [V, B, C] -> the K terms T_k(L~) x side by side, [V, B, K, C]: T_0 = x, T_1 = L~ x,
// T_k = 2 L~ T_{k-1} - T_{k-2}. One pass over the Laplacian per term, no temporaries.
torch::Tensor chebyshevTerms(const ScaledLaplacian& laplacian, const torch::Tensor& x, int64_t order) {
  const int64_t vertices = x.size(0), samples = x.size(1), channels = x.size(2);
  torch::Tensor terms = torch::empty({vertices, samples, order, channels}, x.options());
  terms.select(2, 0).copy_(x);
  AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "chebyshevTerms", [&] {
    if (order > 1) {
      laplacianStep<scalar_t>(laplacian, samples, channels, scalar_t(1), termRows<scalar_t>(terms, 0), nullptr, nullptr,
                              termRows<scalar_t>(terms, 1));
    }
    for (int64_t k = 2; k < order; ++k) {
      const SampleRows<scalar_t> beforePrevious = termRows<scalar_t>(terms, k - 2);
      laplacianStep<scalar_t>(laplacian, samples, channels, scalar_t(2), termRows<scalar_t>(terms, k - 1), nullptr,
                              &beforePrevious, termRows<scalar_t>(terms, k));
    }
  });
  return terms;
}

// [V, B, K, C] -> sum_k T_k(L~) G_k, [V, B, C]: the adjoint of chebyshevTerms (L~ is symmetric, so each
// T_k(L~) is its own adjoint), and the output of a layer that applies its weights first; by Clenshaw's recurrence
// c_k = G_k + 2 L~ c_{k+1} - c_{k+2}, result G_0 + L~ c_1 - c_2: again one pass per term.
torch::Tensor chebyshevAdjoint(const ScaledLaplacian& laplacian, const torch::Tensor& termGradients) {
  const int64_t vertices = termGradients.size(0), samples = termGradients.size(1), order = termGradients.size(2),
                channels = termGradients.size(3);
  if (order == 1) return termGradients.select(2, 0).contiguous();
  torch::Tensor result = torch::empty({vertices, samples, channels}, termGradients.options());
  AT_DISPATCH_FLOATING_TYPES(termGradients.scalar_type(), "chebyshevAdjoint", [&] {
    // c_{K-1} = G_{K-1}, c_{K-2} = G_{K-2} + 2 L~ c_{K-1}; then two buffers take turns.
    torch::Tensor next = termGradients.select(2, order - 1).contiguous();  // c_{k+1}
    torch::Tensor afterNext;                                                // c_{k+2}
    for (int64_t k = order - 2; k >= 1; --k) {
      torch::Tensor current = afterNext.defined() ? afterNext : torch::empty_like(next);
      const SampleRows<scalar_t> plus = termRows<scalar_t>(termGradients, k);
      const SampleRows<scalar_t> minus = blockRows<scalar_t>(current);  // c_{k+2}, overwritten by c_k
      laplacianStep<scalar_t>(laplacian, samples, channels, scalar_t(2), blockRows<scalar_t>(next), &plus,
                              afterNext.defined() ? &minus : nullptr, blockRows<scalar_t>(current));
      afterNext = next;
      next = current;
    }
    const SampleRows<scalar_t> plus = termRows<scalar_t>(termGradients, 0);
    SampleRows<scalar_t> minus;
    if (afterNext.defined()) minus = blockRows<scalar_t>(afterNext);
    laplacianStep<scalar_t>(laplacian, samples, channels, scalar_t(1), blockRows<scalar_t>(next), &plus,
                            afterNext.defined() ? &minus : nullptr, blockRows<scalar_t>(result));
  });
  return result;
}

ScaledLaplacian laplacianOf(AutogradContext* context) {
  ScaledLaplacian laplacian;
  laplacian.rowStart = context->saved_data["rowStart"].toTensor();
  laplacian.columns = context->saved_data["columns"].toTensor();
  laplacian.values = context->saved_data["values"].toTensor();
  laplacian.vertexCount = laplacian.rowStart.numel() - 1;
  return laplacian;
}

void saveLaplacian(AutogradContext* context, const ScaledLaplacian& laplacian) {
  // The structure travels as tensors in the graph, so the graph never outlives what it reads.
  context->saved_data["rowStart"] = laplacian.rowStart;
  context->saved_data["columns"] = laplacian.columns;
  context->saved_data["values"] = laplacian.values;
}

torch::Tensor applyTerms(const ScaledLaplacian& laplacian, const torch::Tensor& x, int64_t order);
torch::Tensor applyAdjoint(const ScaledLaplacian& laplacian, const torch::Tensor& termGradients);

// The two maps are linear and each other's adjoint, so each one's backward is the other, applied as a
// function again: gradients of gradients (a critic's gradient penalty) stay exact to any order.
class ChebyshevTermsFunction : public torch::autograd::Function<ChebyshevTermsFunction> {
 public:
  static torch::Tensor forward(AutogradContext* context, const torch::Tensor& x, const torch::Tensor& rowStart,
                               const torch::Tensor& columns, const torch::Tensor& values, int64_t order) {
    const ScaledLaplacian laplacian{rowStart.numel() - 1, rowStart, columns, values};
    saveLaplacian(context, laplacian);
    return chebyshevTerms(laplacian, x.contiguous(), order);
  }
  static tensor_list backward(AutogradContext* context, tensor_list gradOutputs) {
    return {applyAdjoint(laplacianOf(context), gradOutputs[0].contiguous()), torch::Tensor(), torch::Tensor(),
            torch::Tensor(), torch::Tensor()};
  }
};

class ChebyshevAdjointFunction : public torch::autograd::Function<ChebyshevAdjointFunction> {
 public:
  static torch::Tensor forward(AutogradContext* context, const torch::Tensor& termGradients,
                               const torch::Tensor& rowStart, const torch::Tensor& columns,
                               const torch::Tensor& values) {
    const ScaledLaplacian laplacian{rowStart.numel() - 1, rowStart, columns, values};
    saveLaplacian(context, laplacian);
    context->saved_data["order"] = termGradients.size(2);
    return chebyshevAdjoint(laplacian, termGradients.contiguous());
  }
  static tensor_list backward(AutogradContext* context, tensor_list gradOutputs) {
    return {applyTerms(laplacianOf(context), gradOutputs[0].contiguous(), context->saved_data["order"].toInt()),
            torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

torch::Tensor applyTerms(const ScaledLaplacian& laplacian, const torch::Tensor& x, int64_t order) {
  return ChebyshevTermsFunction::apply(x, laplacian.rowStart, laplacian.columns, laplacian.values, order);
}

torch::Tensor applyAdjoint(const ScaledLaplacian& laplacian, const torch::Tensor& termGradients) {
  return ChebyshevAdjointFunction::apply(termGradients, laplacian.rowStart, laplacian.columns, laplacian.values);
}

// Rows per block of the layer's linear map: at least a few hundred, to keep BLAS at full speed, and at most
// a quarter of each thread's share, so that the threads stay balanced.
int64_t productBlockRows(int64_t rows) {
  const int64_t threads = std::max(1, at::get_num_threads());
  return std::max<int64_t>(256, (rows + 4 * threads - 1) / (4 * threads));
}

// out = a b (+ bias) for a [R, K] and b [K, N], the rows in blocks over torch's threads: BLAS runs
// single-threaded here (useSingleThreadedBlas), so one call on the whole matrix would leave the other
// cores idle.
torch::Tensor rowBlockProduct(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& bias) {
  const int64_t rows = a.size(0), rowsPerBlock = productBlockRows(rows);
  const int64_t blocks = (rows + rowsPerBlock - 1) / rowsPerBlock;
  torch::Tensor out = torch::empty({rows, b.size(1)}, a.options());
  parallelChunks(blocks, grainForWork(rowsPerBlock * a.size(1) * b.size(1)), [&](int64_t begin, int64_t end) {
    for (int64_t block = begin; block < end; ++block) {
      const int64_t first = block * rowsPerBlock, count = std::min(rowsPerBlock, rows - first);
      torch::Tensor target = out.narrow(0, first, count);
      if (bias.defined()) {
        multiplyAddBias(target, a.narrow(0, first, count), b, bias);
      } else {
        multiplyInto(target, a.narrow(0, first, count), b);
      }
    }
  });
  return out;
}

// a^T g for a [R, K] and g [R, N]: each thread sums its row blocks, then the threads' sums are added, in
// an order fixed by the thread count.
torch::Tensor rowBlockTransposedProduct(const torch::Tensor& a, const torch::Tensor& g) {
  const int64_t rows = a.size(0), rowsPerBlock = productBlockRows(rows);
  const int64_t blocks = (rows + rowsPerBlock - 1) / rowsPerBlock;
  torch::Tensor partial = torch::zeros({at::get_num_threads(), a.size(1), g.size(1)}, a.options());
  parallelChunks(blocks, grainForWork(rowsPerBlock * a.size(1) * g.size(1)), [&](int64_t begin, int64_t end) {
    torch::Tensor sum = partial.select(0, at::get_thread_num());
    for (int64_t block = begin; block < end; ++block) {
      const int64_t first = block * rowsPerBlock, count = std::min(rowsPerBlock, rows - first);
      multiplyInto(sum, a.narrow(0, first, count).t(), g.narrow(0, first, count), 1.0F);
    }
  });
  return partial.sum(0);
}

// a b (+ bias) with its gradients in row blocks; under create_graph (a critic's gradient penalty) the
// gradients are torch's own products, so that they are differentiable again.
class RowBlockProductFunction : public torch::autograd::Function<RowBlockProductFunction> {
 public:
  static torch::Tensor forward(AutogradContext* context, const torch::Tensor& a, const torch::Tensor& b,
                               const torch::Tensor& bias) {
    context->save_for_backward({a, b});
    const bool hasBias = bias.numel() > 0;
    context->saved_data["bias"] = hasBias;
    return rowBlockProduct(a.contiguous(), b.detach(), hasBias ? bias.detach() : torch::Tensor());
  }
  static tensor_list backward(AutogradContext* context, tensor_list gradOutputs) {
    const auto saved = context->get_saved_variables();
    const torch::Tensor &a = saved[0], &b = saved[1];
    const torch::Tensor g = gradOutputs[0].contiguous();
    const bool differentiable = torch::GradMode::is_enabled();
    tensor_list grads(3);
    if (context->needs_input_grad(0)) {
      grads[0] = differentiable ? g.mm(b.t()) : rowBlockProduct(g, b.t(), torch::Tensor());
    }
    if (context->needs_input_grad(1)) {
      grads[1] = differentiable ? a.t().mm(g) : rowBlockTransposedProduct(a.contiguous(), g);
    }
    if (context->saved_data["bias"].toBool() && context->needs_input_grad(2)) grads[2] = g.sum(0);
    return grads;
  }
};

// Without a bias, an empty tensor stands in for it: autograd functions take no undefined tensors.
torch::Tensor product(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& bias = {}) {
  return RowBlockProductFunction::apply(a, b, bias.defined() ? bias : torch::empty({0}, a.options()));
}

}  // namespace

ScaledLaplacian scaledLaplacian(const Mesh& mesh) {
  const size_t vertexCount = mesh.vertexCount();
  std::vector<std::vector<int64_t>> neighbours(vertexCount);
  for (const Triangle& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = t[k], b = t[(k + 1) % 3];
      if (a < 0 || b < 0 || static_cast<size_t>(a) >= vertexCount || static_cast<size_t>(b) >= vertexCount) {
        throw std::invalid_argument("scaled Laplacian: triangle index out of range 0.." +
                                    std::to_string(vertexCount - 1));
      }
      if (a == b) continue;
      neighbours[a].push_back(b);
      neighbours[b].push_back(a);
    }
  }
  size_t edgeCount = 0;
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    edgeCount += list.size();
  }
  ScaledLaplacian laplacian;
  laplacian.vertexCount = static_cast<int64_t>(vertexCount);
  laplacian.rowStart = torch::empty({static_cast<int64_t>(vertexCount) + 1}, torch::kInt64);
  laplacian.columns = torch::empty({static_cast<int64_t>(edgeCount)}, torch::kInt64);
  laplacian.values = torch::empty({static_cast<int64_t>(edgeCount)}, torch::kFloat32);
  int64_t* rowStart = laplacian.rowStart.data_ptr<int64_t>();
  int64_t* columns = laplacian.columns.data_ptr<int64_t>();
  float* values = laplacian.values.data_ptr<float>();
  int64_t e = 0;
  for (size_t v = 0; v < vertexCount; ++v) {
    rowStart[v] = e;
    for (int64_t w : neighbours[v]) {
      columns[e] = w;
      values[e] = static_cast<float>(-1.0 / std::sqrt(static_cast<double>(neighbours[v].size()) *
                                                      static_cast<double>(neighbours[w].size())));
      ++e;
    }
  }
  rowStart[vertexCount] = e;
  return laplacian;
}

ChebConvImpl::ChebConvImpl(const ChebConvOptions& options)
    : inChannels_(options.inChannels()),
      outChannels_(options.outChannels()),
      order_(options.order()),
      elu_(options.elu()),
      laplacian_(options.laplacian()) {
  const int64_t inChannels = inChannels_, outChannels = outChannels_, order = order_;
  if (inChannels < 1 || outChannels < 1 || order < 1 || laplacian_.vertexCount < 1 ||
      laplacian_.rowStart.numel() != laplacian_.vertexCount + 1) {
    throw std::invalid_argument("ChebConv: expected positive channels and order and a Laplacian of " +
                                std::to_string(laplacian_.vertexCount) + " vertices, got order " +
                                std::to_string(order));
  }
  useSingleThreadedBlas();  // OpenBLAS threads would fight torch's for the cores in the products
  linear_ = register_module("linear", torch::nn::Linear(order * inChannels, outChannels));
}

torch::Tensor ChebConvImpl::forward(const torch::Tensor& x) {
  if (x.dim() != 3 || x.size(1) != laplacian_.vertexCount || x.size(2) != inChannels_ ||
      x.scalar_type() != linear_->weight.scalar_type()) {
    throw std::invalid_argument("ChebConv: expected an input [B, " + std::to_string(laplacian_.vertexCount) + ", " +
                                std::to_string(inChannels_) + "] of the weights' type, got " + c10::str(x.sizes()) +
                                " " + c10::toString(x.scalar_type()));
  }
  // The terms are stacked per vertex and sample ([V, B, K, C]), the layout of the weights' columns, so
  // all K terms meet the weights in one product. A layer that narrows (Cout < Cin) applies the weights
  // first and sums T_k(L~) (x W_k) by Clenshaw's recurrence, so its Laplacian passes run over the fewer
  // channels. Samples go in groups whose terms stay below glibc's mmap threshold: larger blocks are mapped
  // fresh on every step, and their page faults cost more than the arithmetic (a 6,402-vertex batch of 16
  // at 16 channels and K = 6 is 39 MB), and, when no backward will read them, that fit the caches.
  const int64_t batch = x.size(0), vertices = x.size(1);
  const bool weightsFirst = outChannels_ < inChannels_;
  const int64_t termChannels = weightsFirst ? outChannels_ : inChannels_;
  const int64_t bytesPerSample = vertices * order_ * termChannels * static_cast<int64_t>(x.element_size());
  const int64_t budget = torch::GradMode::is_enabled() ? kTermBytesPerGroup : kInferenceTermBytesPerGroup;
  const int64_t groupSize = std::max<int64_t>(1, budget / bytesPerSample);
  const torch::Tensor& weight = linear_->weight;  // [Cout, K * Cin], term major
  const torch::Tensor weightsByTerm =             // [Cin, K * Cout], term major
      weightsFirst ? weight.view({outChannels_, order_, inChannels_}).permute({2, 1, 0}).reshape(
                         {inChannels_, order_ * outChannels_})
                   : torch::Tensor();
  std::vector<torch::Tensor> groups;
  for (int64_t first = 0; first < batch; first += groupSize) {
    const int64_t samples = std::min(groupSize, batch - first);
    const torch::Tensor groupRows = x.narrow(0, first, samples).permute({1, 0, 2}).contiguous();
    if (weightsFirst) {
      const torch::Tensor perTerm = product(groupRows.view({vertices * samples, inChannels_}), weightsByTerm);
      groups.push_back(applyAdjoint(laplacian_, perTerm.view({vertices, samples, order_, outChannels_})) +
                       linear_->bias);
      continue;
    }
    const torch::Tensor terms = applyTerms(laplacian_, groupRows, order_);
    groups.push_back(product(terms.view({vertices * samples, order_ * inChannels_}), weight.t(), linear_->bias)
                         .view({vertices, samples, outChannels_}));
  }
  // [V, B, Cout] memory seen as [B, V, Cout]: the next Chebyshev layer's transpose is then free.
  const torch::Tensor y = (groups.size() == 1 ? groups.front() : torch::cat(groups, 1)).permute({1, 0, 2});
  return elu_ ? torch::elu(y) : y.contiguous();
}

}  // namespace n3dmm
