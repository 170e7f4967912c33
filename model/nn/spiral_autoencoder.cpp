#include "model/nn/spiral_autoencoder.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "model/nn/cpu_parallel.h"

namespace n3dmm {
namespace {

// A group's widest activation stays below this size. With larger temporaries glibc's heap shrank and grew
// again on every step (brk, then page faults on the fresh pages; measured while tuneAllocatorForTensors was
// compiled out by mistake, which it no longer is).
// Measured on the bundled model (6,402 vertices, 16 channels: 410 KB a sample), 1 thread: decoding 16
// cost 3.6 ms a sample against 1.1 ms in groups, a training step of 16 117 ms against 70 ms.
constexpr int64_t kGroupBytes = 4 * 1024 * 1024;

void checkOperators(const Architecture& architecture, const MeshOperators& operators) {
  architecture.validate();
  const size_t levels = architecture.levelCount();
  if (operators.levelCount() != levels || operators.spirals.size() != levels ||
      operators.spiralLengths.size() != levels || operators.downIndices.size() + 1 != levels ||
      operators.upIndices.size() + 1 != levels || operators.upWeights.size() + 1 != levels) {
    throw std::invalid_argument("spiral network: the architecture has " + std::to_string(levels) +
                                " levels, the mesh operators " + std::to_string(operators.levelCount()));
  }
}

void checkInput(const torch::Tensor& x, int64_t vertices, int64_t channels, const char* what) {
  if (x.dim() != 3 || x.size(1) != vertices || x.size(2) != channels) {
    throw std::invalid_argument(std::string(what) + ": expected input [B, " + std::to_string(vertices) +
                                ", " + std::to_string(channels) + "], got " + c10::str(x.sizes()));
  }
}

std::shared_ptr<torch::nn::Module> levelConv(const Architecture& architecture, const MeshOperators& operators,
                                             size_t level, int64_t in, int64_t out, bool elu) {
  if (architecture.usesSpirals()) {
    return SpiralConv(SpiralConvOptions(in, out, operators.spirals[level], operators.vertexCounts[level],
                                        operators.spiralLengths[level])
                          .elu(elu))
        .ptr();
  }
  if (operators.laplacians.size() != operators.levelCount()) {
    throw std::invalid_argument("Chebyshev network: the mesh operators carry no Laplacian for level " +
                                std::to_string(level));
  }
  return ChebConv(ChebConvOptions(in, out, operators.laplacians[level]).order(architecture.chebOrder).elu(elu)).ptr();
}

torch::Tensor runConv(torch::nn::Module& conv, const torch::Tensor& x, const SampleSpirals& spirals, size_t level) {
  if (auto* spiral = conv.as<SpiralConvImpl>()) {
    return spiral->forward(x, spirals.empty() ? torch::Tensor() : spirals.at(level));
  }
  if (!spirals.empty()) throw std::invalid_argument("per-sample spiral orderings need a spiral network");
  return conv.as<ChebConvImpl>()->forward(x);
}

}  // namespace

SpiralEncoderImpl::SpiralEncoderImpl(const Architecture& architecture, const MeshOperators& templateOrder,
                                     int64_t outputSize, int64_t minibatchGroup, int64_t inputChannels)
    : inputChannels_(inputChannels), minibatchGroup_(minibatchGroup) {
  if (minibatchGroup < 0) throw std::invalid_argument("SpiralEncoder: the minibatch group must be >= 0");
  if (inputChannels < 1) throw std::invalid_argument("SpiralEncoder: the input channels must be >= 1");
  checkOperators(architecture, templateOrder);
  const RenumberedOperators renumbered = renumberForLocality(templateOrder);
  const MeshOperators& operators = renumbered.operators;
  numbering_ = renumbered.levels;
  const size_t levels = architecture.levelCount();
  int64_t channels = inputChannels;
  for (size_t level = 0; level + 1 < levels; ++level) {
    convs_->push_back(levelConv(architecture, operators, level, channels, architecture.encoderFilters[level], true));
    downs_->push_back(DownSample(operators.downIndices[level], operators.vertexCounts[level]));
    channels = architecture.encoderFilters[level];
  }
  inputVertices_ = operators.vertexCounts.front();
  coarseFeatures_ = operators.vertexCounts.back() * channels;
  register_module("convs", convs_);
  register_module("downs", downs_);
  output_ = register_module(
      "output", torch::nn::Linear(coarseFeatures_ + (minibatchGroup_ > 0 ? 1 : 0), outputSize));
}

torch::Tensor SpiralEncoderImpl::forward(const torch::Tensor& x, const SampleSpirals& spirals) {
  checkInput(x, inputVertices_, inputChannels_, "SpiralEncoder");
  const SampleSpirals localSpirals = renumberedSampleSpirals(spirals, numbering_);
  torch::Tensor h = selectVertices(x, numbering_.front().order);
  for (size_t level = 0; level < convs_->size(); ++level) {
    h = downs_[level]->as<DownSample>()->forward(runConv(*convs_[level], h, localSpirals, level));
  }
  // The linear layer reads the coarsest level in the template's order, as its weights were trained.
  h = selectVertices(h, numbering_.back().rank);
  h = h.reshape({h.size(0), coarseFeatures_});
  if (minibatchGroup_ > 0) h = torch::cat({h, minibatchDeviation(h, minibatchGroup_)}, 1);
  return output_->forward(h);
}

torch::Tensor minibatchDeviation(const torch::Tensor& features, int64_t group) {
  const int64_t rows = features.size(0);
  std::vector<torch::Tensor> parts;
  for (int64_t begin = 0; begin < rows; begin += group) {
    const int64_t end = std::min(rows, begin + group);
    const torch::Tensor members = features.slice(0, begin, end);
    const torch::Tensor deviation = (members - members.mean(0, true)).square().mean(0).add(1e-8).sqrt().mean();
    parts.push_back(deviation.expand({end - begin, 1}));
  }
  return torch::cat(parts, 0);
}

SpiralDecoderImpl::SpiralDecoderImpl(const Architecture& architecture, const MeshOperators& templateOrder) {
  checkOperators(architecture, templateOrder);
  const RenumberedOperators renumbered = renumberForLocality(templateOrder);
  const MeshOperators& operators = renumbered.operators;
  numbering_ = renumbered.levels;
  const size_t levels = architecture.levelCount();
  latentSize_ = architecture.latentSize;
  coarseVertices_ = operators.vertexCounts.back();
  coarseChannels_ = architecture.decoderFilters.front();
  dummyVertex_ = architecture.decoderDummyVertex;
  const int64_t inputVertices = coarseVertices_ + (dummyVertex_ ? 1 : 0);
  input_ = register_module("input", torch::nn::Linear(latentSize_, inputVertices * coarseChannels_));
  int64_t channels = coarseChannels_;
  for (size_t step = 0; step + 1 < levels; ++step) {
    const size_t level = levels - 2 - step;
    ups_->push_back(
        UpSample(operators.upIndices[level], operators.upWeights[level], operators.vertexCounts[level + 1]));
    convs_->push_back(
        levelConv(architecture, operators, level, channels, architecture.decoderFilters[step + 1], true));
    channels = architecture.decoderFilters[step + 1];
  }
  register_module("ups", ups_);
  register_module("convs", convs_);
  output_ = register_module("output", levelConv(architecture, operators, 0, channels, 3, false));
}

torch::Tensor SpiralDecoderImpl::forward(const torch::Tensor& z, const SampleSpirals& spirals) {
  if (z.dim() != 2 || z.size(1) != latentSize_) {
    throw std::invalid_argument("SpiralDecoder: expected latent codes [B, " + std::to_string(latentSize_) +
                                "], got " + c10::str(z.sizes()));
  }
  torch::Tensor h = input_->forward(z);
  torch::Tensor dummy;  // the coarsest dummy vertex's features, up-sampled onto the next level's dummy
  if (dummyVertex_) {
    h = h.view({z.size(0), coarseVertices_ + 1, coarseChannels_});
    dummy = h.select(1, coarseVertices_);
    h = h.narrow(1, 0, coarseVertices_);
  } else {
    h = h.view({z.size(0), coarseVertices_, coarseChannels_});
  }
  // The linear layer writes the coarsest level in the template's order, as its weights were trained.
  h = selectVertices(h, numbering_.back().order);
  const SampleSpirals localSpirals = renumberedSampleSpirals(spirals, numbering_);
  const size_t levels = convs_->size() + 1;
  for (size_t step = 0; step < convs_->size(); ++step) {
    const torch::Tensor up = ups_[step]->as<UpSample>()->forward(h);
    h = step == 0 && dummy.defined() ? convs_[step]->as<SpiralConv>()->forward(up, {}, dummy)
                                     : runConv(*convs_[step], up, localSpirals, levels - 2 - step);
  }
  return selectVertices(runConv(*output_, h, localSpirals, 0), numbering_.front().rank);
}

SpiralAutoencoderImpl::SpiralAutoencoderImpl(const Architecture& architecture, const MeshOperators& operators)
    : architecture_(architecture) {
  checkOperators(architecture, operators);
  vertexCount_ = operators.vertexCounts.front();
  encoder_ = register_module("encoder", SpiralEncoder(architecture, operators, architecture.latentSize));
  decoder_ = register_module("decoder", SpiralDecoder(architecture, operators));
}

int64_t SpiralAutoencoderImpl::samplesPerDecodeGroup() const {
  // The widest activations are on the finest level: the first encoder and the last decoder convolution's.
  const int channels = std::max({3, architecture_.encoderFilters.front(), architecture_.decoderFilters.back()});
  return std::max<int64_t>(1, kGroupBytes / (vertexCount_ * channels * static_cast<int64_t>(sizeof(float))));
}

int64_t SpiralAutoencoderImpl::samplesPerGroup() const {
  // A step's group holds at least a sample per thread: the backward kernels share a group's samples among
  // the threads, so a group of one large mesh ran its backward on one core. A decode's groups run one per
  // thread instead, and two 101,841-vertex meshes a group took 18.3 ms a mesh against 8.1 for one.
  return std::max<int64_t>(at::get_num_threads(), samplesPerDecodeGroup());
}

torch::Tensor SpiralAutoencoderImpl::decode(const torch::Tensor& z) {
  // Samples are independent, so without a graph to keep they go through in groups (samplesPerDecodeGroup),
  // one group per thread at a time, each group's own work single-threaded (nested parallel regions run
  // inline).
  const int64_t group = samplesPerDecodeGroup();
  const int64_t batch = z.dim() == 2 ? z.size(0) : 0;
  if (torch::GradMode::is_enabled() || batch <= group) return decoder_->forward(z);
  const std::vector<std::pair<int64_t, int64_t>> groups = sampleGroups(0, batch, group);
  std::vector<torch::Tensor> decoded(groups.size());
  parallelChunks(static_cast<int64_t>(groups.size()), 1, [&](int64_t begin, int64_t end) {
    for (int64_t g = begin; g < end; ++g) {
      const auto [first, last] = groups[static_cast<size_t>(g)];
      decoded[static_cast<size_t>(g)] = decoder_->forward(z.slice(0, first, last));
    }
  });
  return torch::cat(decoded);
}

std::vector<std::pair<int64_t, int64_t>> sampleGroups(int64_t begin, int64_t end, int64_t perGroup) {
  const int64_t count = std::max<int64_t>(0, end - begin);
  const int64_t groups = (count + std::max<int64_t>(1, perGroup) - 1) / std::max<int64_t>(1, perGroup);
  std::vector<std::pair<int64_t, int64_t>> ranges;
  for (int64_t g = 0; g < groups; ++g) {
    ranges.emplace_back(begin + count * g / groups, begin + count * (g + 1) / groups);
  }
  return ranges;
}

int64_t parameterCount(const torch::nn::Module& module) {
  int64_t count = 0;
  for (const torch::Tensor& parameter : module.parameters()) count += parameter.numel();
  return count;
}

}  // namespace n3dmm
