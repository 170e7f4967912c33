#include "model/nn/mesh_pooling.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "model/nn/cpu_parallel.h"

namespace n3dmm {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

// Vertices per parallel task: a few hundred rows amortise the scheduling, and several tasks per sample
// keep both threads busy when a single mesh goes through.
constexpr int64_t kRowsPerTask = 512;

// target (+)= w * source over one vertex's channels, over restrict parameters ("unroll 1" keeps the
// fixed-width loops for the loop vectoriser, which honours restrict; see spiral_conv.cpp).
template <int64_t kChannels, typename T>
inline void scaleRow(const T* __restrict source, T w, T* __restrict target, int64_t channels) {
#pragma GCC unroll 1
  for (int64_t c = 0; c < (kChannels ? kChannels : channels); ++c) target[c] = w * source[c];
}

template <int64_t kChannels, typename T>
inline void addScaledRow(const T* __restrict source, T w, T* __restrict target, int64_t channels) {
#pragma GCC unroll 1
  for (int64_t c = 0; c < (kChannels ? kChannels : channels); ++c) target[c] += w * source[c];
}

// out[b, v] = sum over slots k of weights[v, k] * x[b, sources[v, k]]; weights == nullptr means one slot
// of weight 1 (the down-sampling's selection).
template <int64_t kChannels, typename T>
void gatherRows(const T* x, int64_t inRows, const int64_t* sources, const T* weights, int64_t slots,
                int64_t outRows, int64_t runtimeChannels, int64_t batch, T* out) {
  const int64_t channels = kChannels ? kChannels : runtimeChannels;
  const int64_t tasksPerSample = (outRows + kRowsPerTask - 1) / kRowsPerTask;
  const int64_t grain = grainForWork(std::min(outRows, kRowsPerTask) * slots * channels);
  parallelChunks(batch * tasksPerSample, grain, [&](int64_t begin, int64_t end) {
    for (int64_t task = begin; task < end; ++task) {
      const int64_t b = task / tasksPerSample, first = (task % tasksPerSample) * kRowsPerTask;
      const int64_t last = std::min(outRows, first + kRowsPerTask);
      const T* xb = x + b * inRows * channels;
      for (int64_t v = first; v < last; ++v) {
        T* target = out + (b * outRows + v) * channels;
        scaleRow<kChannels>(xb + sources[v * slots] * channels, weights ? weights[v * slots] : T(1), target,
                            channels);
        for (int64_t k = 1; k < slots; ++k) {
          addScaledRow<kChannels>(xb + sources[v * slots + k] * channels, weights[v * slots + k], target,
                                  channels);
        }
      }
    }
  });
}

// The adjoint of gatherRows: grad x[b, sources[v, k]] += weights[v, k] * grad out[b, v]. Threads own
// whole samples, so the accumulation never races.
template <int64_t kChannels, typename T>
void scatterRows(const T* gradOut, int64_t outRows, const int64_t* sources, const T* weights, int64_t slots,
                 int64_t inRows, int64_t runtimeChannels, int64_t batch, T* gradX) {
  const int64_t channels = kChannels ? kChannels : runtimeChannels;
  parallelChunks(batch, grainForWork(outRows * slots * channels), [&](int64_t begin, int64_t end) {
    for (int64_t b = begin; b < end; ++b) {
      T* gb = gradX + b * inRows * channels;
      for (int64_t v = 0; v < outRows; ++v) {
        const T* source = gradOut + (b * outRows + v) * channels;
        for (int64_t k = 0; k < slots; ++k) {
          const T w = weights ? weights[v * slots + k] : T(1);
          addScaledRow<kChannels>(source, w, gb + sources[v * slots + k] * channels, channels);
        }
      }
    }
  });
}

// Both samplings as one weighted gather with its adjoint; no weights means a plain selection. The weights
// travel as an optional, not a Tensor argument: they take no gradient and may be absent.
class WeightedGatherFunction : public torch::autograd::Function<WeightedGatherFunction> {
 public:
  static torch::Tensor forward(AutogradContext* context, const torch::Tensor& x, const torch::Tensor& sources,
                               const c10::optional<torch::Tensor>& weights, int64_t slots) {
    const torch::Tensor input = x.contiguous();
    const int64_t batch = input.size(0), inRows = input.size(1), channels = input.size(2);
    const int64_t outRows = sources.numel() / slots;
    torch::Tensor out = torch::empty({batch, outRows, channels}, input.options());
    AT_DISPATCH_FLOATING_TYPES(input.scalar_type(), "mesh sampling forward", [&] {
      const scalar_t* w = weights ? weights->data_ptr<scalar_t>() : nullptr;
      withChannelCount(channels, [&](auto known) {
        gatherRows<decltype(known)::value>(input.data_ptr<scalar_t>(), inRows, sources.data_ptr<int64_t>(), w,
                                           slots, outRows, channels, batch, out.data_ptr<scalar_t>());
      });
    });
    context->save_for_backward({sources, weights ? *weights : torch::Tensor()});
    context->saved_data["slots"] = slots;
    context->saved_data["inRows"] = inRows;
    return out;
  }

  static tensor_list backward(AutogradContext* context, tensor_list gradOutputs) {
    const auto saved = context->get_saved_variables();
    const torch::Tensor& sources = saved[0];
    const torch::Tensor& weights = saved[1];
    const int64_t slots = context->saved_data["slots"].toInt(),
                  inRows = context->saved_data["inRows"].toInt();
    if (torch::GradMode::is_enabled()) {
      // Under create_graph the adjoint must be differentiable in the incoming gradient: the same scatter
      // composed of torch operations.
      const torch::Tensor& grad = gradOutputs[0];
      const int64_t batch = grad.size(0), outRows = grad.size(1), channels = grad.size(2);
      const torch::Tensor contributions =
          weights.defined() ? grad.unsqueeze(2) * weights.to(grad.scalar_type()).view({1, outRows, slots, 1})
                            : grad;
      const torch::Tensor gradX =
          torch::zeros({batch, inRows, channels}, grad.options())
              .index_add(1, sources.reshape({-1}), contributions.reshape({batch, outRows * slots, channels}));
      return {gradX, torch::Tensor(), torch::Tensor(), torch::Tensor()};
    }
    const torch::Tensor grad = gradOutputs[0].contiguous();
    const int64_t batch = grad.size(0), outRows = grad.size(1), channels = grad.size(2);
    torch::Tensor gradX = torch::zeros({batch, inRows, channels}, grad.options());
    AT_DISPATCH_FLOATING_TYPES(grad.scalar_type(), "mesh sampling backward", [&] {
      const scalar_t* w = weights.defined() ? weights.data_ptr<scalar_t>() : nullptr;
      withChannelCount(channels, [&](auto known) {
        scatterRows<decltype(known)::value>(grad.data_ptr<scalar_t>(), outRows, sources.data_ptr<int64_t>(),
                                            w, slots, inRows, channels, batch, gradX.data_ptr<scalar_t>());
      });
    });
    return {gradX, torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

void checkInput(const torch::Tensor& x, int64_t rows, const char* what) {
  if (x.dim() != 3 || x.size(1) != rows) {
    throw std::invalid_argument(std::string(what) + ": expected input [B, " + std::to_string(rows) +
                                ", C], got " + c10::str(x.sizes()));
  }
}

}  // namespace

DownSampleImpl::DownSampleImpl(torch::Tensor keptIndices, int64_t fineCount) : fineCount_(fineCount) {
  if (keptIndices.dim() != 1 || keptIndices.scalar_type() != torch::kInt64 || keptIndices.numel() < 1 ||
      keptIndices.min().item<int64_t>() < 0 || keptIndices.max().item<int64_t>() >= fineCount) {
    throw std::invalid_argument("DownSample: expected int64 kept indices [V_coarse] in 0.." +
                                std::to_string(fineCount - 1));
  }
  kept_ = keptIndices.contiguous().clone();
}

torch::Tensor selectVertices(const torch::Tensor& x, const torch::Tensor& rows) {
  if (x.dim() != 3) throw std::invalid_argument("selectVertices: expected input [B, V, C], got " + c10::str(x.sizes()));
  return WeightedGatherFunction::apply(x, rows, c10::optional<torch::Tensor>(), 1);
}

torch::Tensor DownSampleImpl::forward(const torch::Tensor& x) {
  checkInput(x, fineCount_, "DownSample");
  return selectVertices(x, kept_);
}

UpSampleImpl::UpSampleImpl(torch::Tensor indices, torch::Tensor weights, int64_t coarseCount)
    : coarseCount_(coarseCount) {
  if (indices.dim() != 2 || indices.size(1) != 3 || indices.size(0) < 1 ||
      indices.scalar_type() != torch::kInt64 || weights.sizes() != indices.sizes() ||
      !weights.is_floating_point() || indices.min().item<int64_t>() < 0 ||
      indices.max().item<int64_t>() >= coarseCount) {
    throw std::invalid_argument("UpSample: expected int64 indices in 0.." + std::to_string(coarseCount - 1) +
                                " and float weights, both [V_fine, 3]");
  }
  indices_ = indices.contiguous().clone();
  weights_ = register_buffer("weights", weights.contiguous().clone());
}

torch::Tensor UpSampleImpl::forward(const torch::Tensor& x) {
  checkInput(x, coarseCount_, "UpSample");
  const torch::Tensor weights =
      weights_.scalar_type() == x.scalar_type() ? weights_ : weights_.to(x.scalar_type());
  return WeightedGatherFunction::apply(x, indices_, c10::optional<torch::Tensor>(weights.contiguous()), 3);
}

}  // namespace n3dmm
