#include "model/nn/cheb_conv.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/nn/cpu_parallel.h"

namespace n3dmm {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

// x is [V, W] (every sample's channels side by side): each output row is a short weighted sum of
// neighbour rows, read once, with no [E, W] intermediate.
torch::Tensor compressedRowProduct(const torch::Tensor& rowStarts, const torch::Tensor& columnIndices,
                                   const torch::Tensor& weights, const torch::Tensor& x) {
  const int64_t vertices = x.size(0), width = x.size(1);
  torch::Tensor y = torch::empty_like(x);
  AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "laplacianProduct", [&] {
    const scalar_t* in = x.data_ptr<scalar_t>();
    scalar_t* out = y.data_ptr<scalar_t>();
    const int64_t* rowStart = rowStarts.data_ptr<int64_t>();
    const int64_t* columns = columnIndices.data_ptr<int64_t>();
    const float* values = weights.data_ptr<float>();
    parallelChunks(vertices, grainForWork(7 * width), [&](int64_t begin, int64_t end) {
      for (int64_t v = begin; v < end; ++v) {
        scalar_t* __restrict target = out + v * width;
        std::fill(target, target + width, scalar_t(0));
        for (int64_t e = rowStart[v]; e < rowStart[v + 1]; ++e) {
          const scalar_t* __restrict source = in + columns[e] * width;
          const auto weight = static_cast<scalar_t>(values[e]);
          for (int64_t c = 0; c < width; ++c) target[c] += weight * source[c];
        }
      }
    });
  });
  return y;
}

class LaplacianProductFunction : public torch::autograd::Function<LaplacianProductFunction> {
 public:
  // The structure travels as tensors in the graph, so the graph never outlives what it reads.
  static torch::Tensor forward(AutogradContext* context, const torch::Tensor& x, const torch::Tensor& rowStart,
                               const torch::Tensor& columns, const torch::Tensor& values) {
    context->saved_data["rowStart"] = rowStart;
    context->saved_data["columns"] = columns;
    context->saved_data["values"] = values;
    return compressedRowProduct(rowStart, columns, values, x.contiguous());
  }

  // The Laplacian is symmetric: the gradient is the same product, applied as a function again so that
  // gradients of gradients (a critic's gradient penalty) stay exact.
  static tensor_list backward(AutogradContext* context, tensor_list gradOutputs) {
    return {apply(gradOutputs[0], context->saved_data["rowStart"].toTensor(),
                  context->saved_data["columns"].toTensor(), context->saved_data["values"].toTensor()),
            torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

torch::Tensor applyLaplacian(const ScaledLaplacian& laplacian, const torch::Tensor& rows) {
  return LaplacianProductFunction::apply(rows, laplacian.rowStart, laplacian.columns, laplacian.values);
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

ChebConvImpl::ChebConvImpl(int64_t inChannels, int64_t outChannels, ScaledLaplacian laplacian, int64_t order,
                           bool elu)
    : inChannels_(inChannels), outChannels_(outChannels), order_(order), elu_(elu), laplacian_(std::move(laplacian)) {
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
  // The recurrence runs in [V, B * C] rows, the product's own layout; each term meets its block of the
  // weights right away ([V * B, C] x [C, Cout]), so the K terms are never stacked or transposed.
  const int64_t batch = x.size(0), vertices = x.size(1), channels = x.size(2);
  const torch::Tensor& weight = linear_->weight;
  auto weightsOf = [&](int64_t k) { return weight.narrow(1, k * channels, channels).t(); };
  auto rows = [&](const torch::Tensor& term) { return term.view({vertices * batch, channels}); };
  std::vector<torch::Tensor> terms{x.permute({1, 0, 2}).contiguous().view({vertices, batch * channels})};
  torch::Tensor y = torch::mm(rows(terms[0]), weightsOf(0));
  for (int64_t k = 1; k < order_; ++k) {
    const torch::Tensor product = applyLaplacian(laplacian_, terms.back());
    terms.push_back(k == 1 ? product : 2 * product - terms[terms.size() - 2]);
    y = torch::addmm(y, rows(terms.back()), weightsOf(k));
  }
  // [V, B, Cout] memory seen as [B, V, Cout]: the next Chebyshev layer's transpose is then free.
  y = y.view({vertices, batch, outChannels_}).permute({1, 0, 2}) + linear_->bias;
  return elu_ ? torch::elu(y) : y.contiguous();
}

}  // namespace n3dmm
