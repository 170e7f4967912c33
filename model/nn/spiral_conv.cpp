#include "model/nn/spiral_conv.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/nn/cpu_parallel.h"
#include "model/nn/matrix_product.h"

namespace n3dmm {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

// Gathered rows per block: enough for BLAS to run at full speed, few enough (about 256 KB) that the block
// stays in the core's cache between the gather and the product. The [B, V, L * Cin] matrix never exists.
// The blocks of one sample are a multiple of the thread count, so that a single mesh splits evenly.
int64_t blockRows(int64_t width, int64_t vertexCount) {
  const int64_t threads = std::max(1, at::get_num_threads());
  const int64_t rows = std::min(vertexCount, std::max<int64_t>(16, 65536 / width));
  const int64_t blocks = (vertexCount + rows - 1) / rows;
  const int64_t evenBlocks = (blocks + threads - 1) / threads * threads;
  return std::max<int64_t>(1, (vertexCount + evenBlocks - 1) / evenBlocks);
}

struct SpiralShape {
  int64_t batch, vertices, length, in, out, width, rows, blocks;
};

SpiralShape shapeOf(const torch::Tensor& x, const torch::Tensor& weight, int64_t length) {
  SpiralShape s{};
  s.batch = x.size(0);
  s.vertices = x.size(1);
  s.length = length;
  s.in = x.size(2);
  s.out = weight.size(0);
  s.width = length * s.in;
  s.rows = blockRows(s.width, s.vertices);
  s.blocks = (s.vertices + s.rows - 1) / s.rows;
  return s;
}

// Row copies and sums over restrict parameters, so that the compiler knows source and target do not
// overlap. A fixed-size copy becomes inline vector moves (a copy loop would become a library call per
// row). A fully unrolled fixed-width sum would be left to the straight-line vectoriser, which loses the
// restrict knowledge and emits scalar code: "unroll 1" keeps the loop for the loop vectoriser.
template <int64_t kChannels, typename T>
inline void copyRow(const T* __restrict source, T* __restrict target, int64_t channels) {
  if constexpr (kChannels > 0) {
    std::memcpy(target, source, sizeof(T) * kChannels);
  } else {
    std::memcpy(target, source, sizeof(T) * static_cast<size_t>(channels));
  }
}

template <int64_t kChannels, typename T>
inline void addRow(const T* __restrict source, T* __restrict target, int64_t channels) {
#pragma GCC unroll 1
  for (int64_t c = 0; c < (kChannels ? kChannels : channels); ++c) target[c] += source[c];
}

// block[r] = the spiral of vertex row0 + r, neighbour after neighbour; the padding index reads zeros.
// kChannels: the input width when known at compile time, 0 otherwise.
template <int64_t kChannels, typename T>
void gatherBlock(const T* x, const int64_t* spiral, const SpiralShape& s, int64_t row0, int64_t rows,
                 T* block) {
  const int64_t channels = kChannels ? kChannels : s.in;
  for (int64_t r = 0; r < rows; ++r) {
    const int64_t* neighbours = spiral + (row0 + r) * s.length;
    T* target = block + r * s.width;
    for (int64_t l = 0; l < s.length; ++l, target += channels) {
      const int64_t v = neighbours[l];
      if (v == s.vertices) {
        std::fill(target, target + channels, T(0));
      } else {
        copyRow<kChannels>(x + v * channels, target, channels);
      }
    }
  }
}

// The gather's adjoint: every block entry adds into the vertex it was read from; padding reads drop out.
template <int64_t kChannels, typename T>
void scatterBlock(const T* block, const int64_t* spiral, const SpiralShape& s, int64_t row0, int64_t rows,
                  T* x) {
  const int64_t channels = kChannels ? kChannels : s.in;
  for (int64_t r = 0; r < rows; ++r) {
    const int64_t* neighbours = spiral + (row0 + r) * s.length;
    const T* source = block + r * s.width;
    for (int64_t l = 0; l < s.length; ++l, source += channels) {
      const int64_t v = neighbours[l];
      if (v != s.vertices) addRow<kChannels>(source, x + v * channels, channels);
    }
  }
}

// out = grad * ELU'(pre-activation), written with the ELU's output y: 1 where y > 0, y + 1 (= exp(pre))
// elsewhere, that is min(y + 1, 1): branch-free, so that it vectorises.
template <typename T>
void eluGradient(const T* __restrict grad, const T* __restrict y, int64_t count, T* __restrict out) {
  for (int64_t i = 0; i < count; ++i) {
    T slope = y[i] + T(1);
    slope = std::min(slope, T(1));  // on a local: a min instruction, where a select on memory would branch
    out[i] = grad[i] * slope;
  }
}

// bias[o] += sum over rows of grad[r, o].
template <typename T>
void addColumnSums(const T* __restrict grad, int64_t rows, int64_t columns, T* __restrict bias) {
  for (int64_t r = 0; r < rows; ++r) {
    for (int64_t o = 0; o < columns; ++o) bias[o] += grad[r * columns + o];
  }
}

torch::Tensor blockTensor(void* data, int64_t rows, int64_t columns, const torch::Tensor& like) {
  return torch::from_blob(data, {rows, columns}, like.options());
}

// Spirals are [V * L] shared by the batch or [B, V * L], one ordering per sample (the ordering ablations):
// the offset from one sample's spirals to the next.
int64_t spiralStride(const torch::Tensor& spiral) { return spiral.dim() == 2 ? spiral.size(1) : 0; }

// A narrowing layer (Cout < Cin, e.g. the decoder's last, 16 -> 3) applies its weights first: per vertex
// P[u] = x[u] W' with W' [Cin, L * Cout] (W'[c, l Cout + o] = W[o, l Cin + c]), then y[v] = b + the sum over
// spiral slots l of P[spiral[v, l]]'s l-th Cout columns. The product then has L * Cout columns where the
// gathered form has Cout: BLAS's kernels fill 16 lanes and waste most of them on 3 columns.
torch::Tensor weightsByPosition(const torch::Tensor& weight, int64_t length, int64_t in) {  // -> [Cin, L * Cout]
  const int64_t out = weight.size(0);
  return weight.view({out, length, in}).permute({2, 1, 0}).reshape({in, length * out});
}

// y[b, v] = bias + sum over slots of positions[b, spiral[v, l], l]; padding slots add nothing. The usual
// widths (kOut > 0) sum on the stack, in registers: a sum in y itself would wait on its own stores.
template <int64_t kOut, typename T>
void sumSpiralPositions(const T* positions, const int64_t* spiral, int64_t stride, const SpiralShape& s,
                        const T* bias, int64_t b, int64_t row0, int64_t rows, T* y) {
  const int64_t out = kOut ? kOut : s.out, rowWidth = s.length * out;
  const T* samplePositions = positions + b * s.vertices * rowWidth;
  T fixedSum[kOut ? kOut : 1];
  T* sum = kOut ? fixedSum : threadScratch<T>(1, static_cast<size_t>(out));
  for (int64_t v = row0; v < row0 + rows; ++v) {
    const int64_t* neighbours = spiral + b * stride + v * s.length;
    std::copy(bias, bias + out, sum);
    for (int64_t l = 0; l < s.length; ++l) {
      if (neighbours[l] == s.vertices) continue;
      addRow<kOut>(samplePositions + neighbours[l] * rowWidth + l * out, sum, out);
    }
    std::copy(sum, sum + out, y + (b * s.vertices + v) * out);
  }
}

torch::Tensor narrowingSpiralForward(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                                     const torch::Tensor& spiral, const SpiralShape& s, bool elu) {
  const int64_t stride = spiralStride(spiral), rowWidth = s.length * s.out;
  const torch::Tensor byPosition = weightsByPosition(weight, s.length, s.in);
  const torch::Tensor rowsIn = x.view({s.batch * s.vertices, s.in});
  torch::Tensor positions = torch::empty({s.batch * s.vertices, rowWidth}, x.options());
  torch::Tensor y = torch::empty({s.batch, s.vertices, s.out}, x.options());
  // Several tasks per sample, so that both threads share a single mesh evenly.
  const int64_t rowsPerTask = std::max<int64_t>(64, 8192 / rowWidth);
  const int64_t tasksPerSample = (s.vertices + rowsPerTask - 1) / rowsPerTask;
  const int64_t grain = grainForWork(rowsPerTask * rowWidth * s.in);
  // The products of every sample first: a vertex's sum reads its neighbours' rows, which other tasks compute.
  parallelChunks(s.batch * tasksPerSample, grain, [&](int64_t begin, int64_t end) {
    for (int64_t task = begin; task < end; ++task) {
      const int64_t b = task / tasksPerSample, row0 = (task % tasksPerSample) * rowsPerTask;
      const int64_t first = b * s.vertices + row0, rows = std::min(rowsPerTask, s.vertices - row0);
      torch::Tensor target = positions.narrow(0, first, rows);
      multiplyInto(target, rowsIn.narrow(0, first, rows), byPosition);
    }
  });
  AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "SpiralConv narrowing forward", [&] {
    parallelChunks(s.batch * tasksPerSample, grain, [&](int64_t begin, int64_t end) {
      for (int64_t task = begin; task < end; ++task) {
        const int64_t b = task / tasksPerSample, row0 = (task % tasksPerSample) * rowsPerTask;
        const int64_t rows = std::min(rowsPerTask, s.vertices - row0);
        withChannelCount(s.out, [&](auto out) {
          sumSpiralPositions<decltype(out)::value>(positions.data_ptr<scalar_t>(), spiral.data_ptr<int64_t>(), stride,
                                                   s, bias.data_ptr<scalar_t>(), b, row0, rows, y.data_ptr<scalar_t>());
        });
        if (elu) {
          torch::Tensor block = y.select(0, b).narrow(0, row0, rows);
          at::elu_(block);
        }
      }
    });
  });
  return y;
}

torch::Tensor spiralForward(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                            const torch::Tensor& spiral, int64_t length, bool elu) {
  const SpiralShape s = shapeOf(x, weight, length);
  if (s.out < s.in) return narrowingSpiralForward(x, weight, bias, spiral, s, elu);
  const int64_t stride = spiralStride(spiral);
  torch::Tensor y = torch::empty({s.batch, s.vertices, s.out}, x.options());
  const torch::Tensor weightT = weight.t();
  const int64_t grain = grainForWork(s.rows * s.width * s.out);
  AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "SpiralConv forward", [&] {
    const scalar_t* xData = x.data_ptr<scalar_t>();
    const int64_t* spiralData = spiral.data_ptr<int64_t>();
    withChannelCount(s.in, [&](auto channels) {
      parallelChunks(s.batch * s.blocks, grain, [&](int64_t begin, int64_t end) {
        scalar_t* block = threadScratch<scalar_t>(0, static_cast<size_t>(s.rows * s.width));
        for (int64_t task = begin; task < end; ++task) {
          const int64_t b = task / s.blocks, row0 = (task % s.blocks) * s.rows;
          const int64_t rows = std::min(s.rows, s.vertices - row0);
          gatherBlock<decltype(channels)::value>(xData + b * s.vertices * s.in, spiralData + b * stride, s, row0,
                                                 rows, block);
          torch::Tensor out = y.select(0, b).narrow(0, row0, rows);
          multiplyAddBias(out, blockTensor(block, rows, s.width, x), weightT, bias);
          if (elu) at::elu_(out);
        }
      });
    });
  });
  return y;
}

// The narrowing layer's backward, per sample: the output gradient scattered back onto the positions
// (grad P[spiral[v, l], l] += grad y[v]), then grad W' = x^T grad P and grad x = grad P W'^T, two full-width
// products. Threads own whole samples, as in the gathered form.
tensor_list narrowingSpiralBackward(const torch::Tensor& gradY, const torch::Tensor& x, const torch::Tensor& weight,
                                    const torch::Tensor& y, const torch::Tensor& spiral, const SpiralShape& s,
                                    bool elu, bool wantInputGrad) {
  const int64_t stride = spiralStride(spiral), rowWidth = s.length * s.out;
  const int threads = at::get_num_threads();
  const torch::Tensor byPosition = weightsByPosition(weight, s.length, s.in);
  torch::Tensor gradX = wantInputGrad ? torch::empty_like(x) : torch::Tensor();
  torch::Tensor gradByPositions = torch::zeros({threads, s.in, rowWidth}, x.options());
  torch::Tensor gradBiases = torch::zeros({threads, s.out}, x.options());
  AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "SpiralConv narrowing backward", [&] {
    parallelChunks(s.batch, grainForWork(2 * s.vertices * rowWidth * s.in), [&](int64_t begin, int64_t end) {
      const int thread = at::get_thread_num();
      scalar_t* gradPre = threadScratch<scalar_t>(1, static_cast<size_t>(s.vertices * s.out));
      scalar_t* gradPositions = threadScratch<scalar_t>(2, static_cast<size_t>(s.vertices * rowWidth));
      scalar_t* gradBias = gradBiases.select(0, thread).data_ptr<scalar_t>();
      torch::Tensor gradByPosition = gradByPositions.select(0, thread);
      const torch::Tensor gradPositionRows = blockTensor(gradPositions, s.vertices, rowWidth, x);
      for (int64_t b = begin; b < end; ++b) {
        const int64_t offset = b * s.vertices * s.out;
        const scalar_t* gradOut = gradY.data_ptr<scalar_t>() + offset;
        if (elu) {
          eluGradient(gradOut, y.data_ptr<scalar_t>() + offset, s.vertices * s.out, gradPre);
          gradOut = gradPre;
        }
        addColumnSums(gradOut, s.vertices, s.out, gradBias);
        std::fill(gradPositions, gradPositions + s.vertices * rowWidth, scalar_t(0));
        const int64_t* sampleSpiral = spiral.data_ptr<int64_t>() + b * stride;
        withChannelCount(s.out, [&](auto out) {
          for (int64_t v = 0; v < s.vertices; ++v) {
            for (int64_t l = 0; l < s.length; ++l) {
              const int64_t u = sampleSpiral[v * s.length + l];
              if (u == s.vertices) continue;
              addRow<decltype(out)::value>(gradOut + v * s.out, gradPositions + u * rowWidth + l * s.out, s.out);
            }
          }
        });
        multiplyInto(gradByPosition, x.select(0, b).t(), gradPositionRows, 1.0F);
        if (wantInputGrad) {
          torch::Tensor gradXb = gradX.select(0, b);
          multiplyInto(gradXb, gradPositionRows, byPosition.t());
        }
      }
    });
  });
  const torch::Tensor gradWeight =
      gradByPositions.sum(0).view({s.in, s.length, s.out}).permute({2, 1, 0}).reshape({s.out, s.length * s.in});
  return {gradX, gradWeight, gradBiases.sum(0)};
}

// Returns {grad x (undefined unless wanted), grad weight, grad bias}.
tensor_list spiralBackward(const torch::Tensor& gradY, const torch::Tensor& x, const torch::Tensor& weight,
                           const torch::Tensor& y, const torch::Tensor& spiral, int64_t length, bool elu,
                           bool wantInputGrad) {
  const SpiralShape s = shapeOf(x, weight, length);
  if (s.out < s.in) return narrowingSpiralBackward(gradY, x, weight, y, spiral, s, elu, wantInputGrad);
  const int64_t stride = spiralStride(spiral);
  const int threads = at::get_num_threads();
  torch::Tensor gradX = wantInputGrad ? torch::zeros_like(x) : torch::Tensor();
  // One weight and bias gradient per thread, summed at the end: threads own whole samples, so the
  // scatter into gradX never races and the sum order is fixed for a given thread count.
  torch::Tensor gradWeights = torch::zeros({threads, s.out, s.width}, x.options());
  torch::Tensor gradBiases = torch::zeros({threads, s.out}, x.options());
  const int64_t grain = grainForWork(2 * s.vertices * s.width * s.out);
  AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "SpiralConv backward", [&] {
    const scalar_t* xData = x.data_ptr<scalar_t>();
    const scalar_t* gradData = gradY.data_ptr<scalar_t>();
    const scalar_t* yData = y.data_ptr<scalar_t>();
    const int64_t* spiralData = spiral.data_ptr<int64_t>();
    withChannelCount(s.in, [&](auto channels) {
      parallelChunks(s.batch, grain, [&](int64_t begin, int64_t end) {
        const int thread = at::get_thread_num();
        scalar_t* block = threadScratch<scalar_t>(0, static_cast<size_t>(s.rows * s.width));
        scalar_t* gradPre = threadScratch<scalar_t>(1, static_cast<size_t>(s.rows * s.out));
        torch::Tensor gradWeight = gradWeights.select(0, thread);
        scalar_t* gradBias = gradBiases.select(0, thread).data_ptr<scalar_t>();
        for (int64_t b = begin; b < end; ++b) {
          for (int64_t k = 0; k < s.blocks; ++k) {
            const int64_t row0 = k * s.rows, rows = std::min(s.rows, s.vertices - row0);
            const int64_t offset = (b * s.vertices + row0) * s.out;
            const scalar_t* gradOut = gradData + offset;
            if (elu) {
              eluGradient(gradOut, yData + offset, rows * s.out, gradPre);
              gradOut = gradPre;
            }
            addColumnSums(gradOut, rows, s.out, gradBias);
            const torch::Tensor g = blockTensor(const_cast<scalar_t*>(gradOut), rows, s.out, x);
            gatherBlock<decltype(channels)::value>(xData + b * s.vertices * s.in, spiralData + b * stride, s, row0,
                                                   rows, block);
            multiplyInto(gradWeight, g.t(), blockTensor(block, rows, s.width, x), 1.0F);
            if (wantInputGrad) {
              torch::Tensor gradBlock = blockTensor(block, rows, s.width, x);
              multiplyInto(gradBlock, g, weight);
              scatterBlock<decltype(channels)::value>(block, spiralData + b * stride, s, row0, rows,
                                                      gradX.data_ptr<scalar_t>() + b * s.vertices * s.in);
            }
          }
        }
      });
    });
  });
  return {gradX, gradWeights.sum(0), gradBiases.sum(0)};
}

// The same convolution composed of differentiable torch operations (with the [B, V, L * Cin] gather it
// otherwise avoids): backward uses it when the gradients must be differentiable themselves, and the rare
// layer whose padding slots read given features [B, Cin] instead of zeros.
torch::Tensor composedSpiralConv(const torch::Tensor& x, const torch::Tensor& weight,
                                 const torch::Tensor& bias, const torch::Tensor& spiral, int64_t length,
                                 bool elu, const torch::Tensor& paddingFeatures = {}) {
  const int64_t batch = x.size(0), vertices = x.size(1), channels = x.size(2);
  const torch::Tensor padded = paddingFeatures.defined() ? torch::cat({x, paddingFeatures.unsqueeze(1)}, 1)
                                                         : torch::constant_pad_nd(x, {0, 0, 0, 1});
  const torch::Tensor gathered =
      spiral.dim() == 2 ? torch::gather(padded, 1, spiral.unsqueeze(2).expand({batch, spiral.size(1), channels}))
                        : padded.index_select(1, spiral);
  const torch::Tensor y = torch::linear(gathered.reshape({batch, vertices, length * channels}), weight, bias);
  return elu ? torch::elu(y) : y;
}

class SpiralConvFunction : public torch::autograd::Function<SpiralConvFunction> {
 public:
  static torch::Tensor forward(AutogradContext* context, const torch::Tensor& x, const torch::Tensor& weight,
                               const torch::Tensor& bias, const torch::Tensor& spiral, int64_t length,
                               bool elu) {
    torch::Tensor y = spiralForward(x.contiguous(), weight.detach(), bias.detach(), spiral, length, elu);
    context->save_for_backward({x, weight, bias, y, spiral});
    context->saved_data["length"] = length;
    context->saved_data["elu"] = elu;
    return y;
  }

  static tensor_list backward(AutogradContext* context, tensor_list gradOutputs) {
    const auto saved = context->get_saved_variables();
    const torch::Tensor &x = saved[0], &weight = saved[1], &bias = saved[2], &y = saved[3],
                        &spiral = saved[4];
    const int64_t length = context->saved_data["length"].toInt();
    const bool elu = context->saved_data["elu"].toBool();
    if (torch::GradMode::is_enabled()) {
      return differentiableBackward(context, gradOutputs[0], x, weight, bias, spiral, length, elu);
    }
    tensor_list grads = spiralBackward(gradOutputs[0].contiguous(), x.contiguous(), weight.detach(), y,
                                       spiral, length, elu, context->needs_input_grad(0));
    return {grads[0], grads[1], grads[2], torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }

 private:
  // Under create_graph (a gradient penalty differentiates the gradients again): the gradients of the
  // composed convolution, recomputed with their own graph. Slower, but exact to any order.
  static tensor_list differentiableBackward(AutogradContext* context, const torch::Tensor& gradY,
                                            const torch::Tensor& x, const torch::Tensor& weight,
                                            const torch::Tensor& bias, const torch::Tensor& spiral,
                                            int64_t length, bool elu) {
    std::vector<torch::Tensor> inputs;
    std::vector<size_t> slots;
    const torch::Tensor* candidates[] = {&x, &weight, &bias};
    for (size_t i = 0; i < 3; ++i) {
      if (context->needs_input_grad(i) && candidates[i]->requires_grad()) {
        inputs.push_back(*candidates[i]);
        slots.push_back(i);
      }
    }
    tensor_list result(6);
    if (inputs.empty()) return result;
    const torch::Tensor y = composedSpiralConv(x, weight, bias, spiral, length, elu);
    const tensor_list grads = torch::autograd::grad({y}, inputs, {gradY}, true, true, true);
    for (size_t k = 0; k < slots.size(); ++k) result[slots[k]] = grads[k];
    return result;
  }
};

}  // namespace

SpiralConvImpl::SpiralConvImpl(const SpiralConvOptions& options)
    : inChannels_(options.inChannels()),
      outChannels_(options.outChannels()),
      vertexCount_(options.vertexCount()),
      spiralLength_(options.spiralLength()),
      elu_(options.elu()) {
  const int64_t inChannels = inChannels_, outChannels = outChannels_, vertexCount = vertexCount_,
                spiralLength = spiralLength_;
  const torch::Tensor& spiral = options.spiral();
  if (inChannels < 1 || outChannels < 1 || vertexCount < 1 || spiralLength < 1 ||
      spiral.numel() != vertexCount * spiralLength || spiral.scalar_type() != torch::kInt64) {
    throw std::invalid_argument("SpiralConv: expected int64 spirals of " + std::to_string(vertexCount) +
                                " x " + std::to_string(spiralLength) + " and positive channels, got " +
                                std::to_string(spiral.numel()) + " indices");
  }
  if (spiral.min().item<int64_t>() < 0 || spiral.max().item<int64_t>() > vertexCount) {
    throw std::invalid_argument("SpiralConv: spiral indices must lie in 0.." + std::to_string(vertexCount));
  }
  useSingleThreadedBlas();
  spiral_ = spiral.reshape({-1}).clone();
  linear_ = register_module("linear", torch::nn::Linear(spiralLength * inChannels, outChannels));
}

torch::Tensor SpiralConvImpl::forward(const torch::Tensor& x, const torch::Tensor& sampleSpirals,
                                      const torch::Tensor& paddingFeatures) {
  if (x.dim() != 3 || x.size(1) != vertexCount_ || x.size(2) != inChannels_ || !x.device().is_cpu() ||
      x.scalar_type() != linear_->weight.scalar_type()) {
    throw std::invalid_argument("SpiralConv: expected a CPU input [B, " + std::to_string(vertexCount_) +
                                ", " + std::to_string(inChannels_) + "] of the weights' type, got " +
                                c10::str(x.sizes()) + " " + c10::toString(x.scalar_type()));
  }
  if (paddingFeatures.defined()) {
    if (sampleSpirals.defined() || paddingFeatures.dim() != 2 || paddingFeatures.size(0) != x.size(0) ||
        paddingFeatures.size(1) != inChannels_) {
      throw std::invalid_argument("SpiralConv: expected padding features [" + std::to_string(x.size(0)) + ", " +
                                  std::to_string(inChannels_) + "] and no per-sample spirals, got " +
                                  c10::str(paddingFeatures.sizes()));
    }
    // Rare (one coarse layer of imported models): torch operations, which differentiate it themselves.
    return composedSpiralConv(x, linear_->weight, linear_->bias, spiral_, spiralLength_, elu_, paddingFeatures);
  }
  if (!sampleSpirals.defined()) {
    return SpiralConvFunction::apply(x, linear_->weight, linear_->bias, spiral_, spiralLength_, elu_);
  }
  if (sampleSpirals.dim() != 2 || sampleSpirals.size(0) != x.size(0) ||
      sampleSpirals.size(1) != vertexCount_ * spiralLength_ || sampleSpirals.scalar_type() != torch::kInt64) {
    throw std::invalid_argument("SpiralConv: expected per-sample int64 spirals [" + std::to_string(x.size(0)) +
                                ", " + std::to_string(vertexCount_ * spiralLength_) + "], got " +
                                c10::str(sampleSpirals.sizes()));
  }
  return SpiralConvFunction::apply(x, linear_->weight, linear_->bias, sampleSpirals.contiguous(), spiralLength_,
                                   elu_);
}

}  // namespace n3dmm
