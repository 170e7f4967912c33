#include "model/nn/spiral_order.h"

#include <stdexcept>

#include "model/core/random.h"

namespace n3dmm {
namespace {

// splitmix64 of one value: consecutive inputs give unrelated outputs.
uint64_t mixed(uint64_t value) { return Random(value).nextU64(); }

constexpr SpiralOrder kOrders[] = {SpiralOrder::Fixed, SpiralOrder::RandomPerMesh, SpiralOrder::RandomPerEpoch,
                                   SpiralOrder::RandomPerMeshAndEpoch};

}  // namespace

std::string spiralOrderName(SpiralOrder order) {
  switch (order) {
    case SpiralOrder::Fixed:
      return "fixed";
    case SpiralOrder::RandomPerMesh:
      return "random-per-mesh";
    case SpiralOrder::RandomPerEpoch:
      return "random-per-epoch";
    case SpiralOrder::RandomPerMeshAndEpoch:
      return "random-per-mesh-and-epoch";
  }
  return "fixed";
}

SpiralOrder parseSpiralOrder(const std::string& name) {
  for (SpiralOrder order : kOrders) {
    if (spiralOrderName(order) == name) return order;
  }
  throw std::invalid_argument("unknown spiral order '" + name +
                              "' (expected fixed, random-per-mesh, random-per-epoch or random-per-mesh-and-epoch)");
}

uint64_t spiralOrderKey(SpiralOrder order, uint64_t seed, int64_t meshIndex, int64_t epoch) {
  const uint64_t base = mixed(seed ^ 0x51A1ull);
  const uint64_t mesh = static_cast<uint64_t>(meshIndex), pass = static_cast<uint64_t>(epoch);
  switch (order) {
    case SpiralOrder::Fixed:
      return 0;
    case SpiralOrder::RandomPerMesh:
      return mixed(base ^ mixed(mesh + 1));
    case SpiralOrder::RandomPerEpoch:
      return mixed(base ^ mixed((pass + 1) << 32));
    case SpiralOrder::RandomPerMeshAndEpoch:
      return mixed(base ^ mixed(mesh + 1) ^ mixed((pass + 1) << 32));
  }
  return 0;
}

SpiralOrderSampler::SpiralOrderSampler(const MeshHierarchy& hierarchy, const std::vector<SpiralSet>& spirals,
                                       const Architecture& architecture) {
  if (!architecture.usesSpirals()) {
    throw std::invalid_argument("spiral orderings apply to spiral networks, not to '" + architecture.convolution +
                                "' convolutions");
  }
  if (spirals.size() != hierarchy.levels.size() || spirals.size() != architecture.levelCount()) {
    throw std::invalid_argument("spiral orderings: expected " + std::to_string(architecture.levelCount()) +
                                " levels of spirals, got " + std::to_string(spirals.size()));
  }
  for (size_t level = 0; level < spirals.size(); ++level) {
    levels_.push_back(buildSpiralAlternatives(hierarchy.levels[level].mesh, spirals[level],
                                              architecture.hops[level], architecture.dilation[level]));
  }
}

SampleSpirals SpiralOrderSampler::draw(const std::vector<uint64_t>& keys) const {
  SampleSpirals result;
  const auto batch = static_cast<int64_t>(keys.size());
  for (size_t level = 0; level < levels_.size(); ++level) {
    const SpiralAlternatives& alternatives = levels_[level];
    const auto vertices = static_cast<int64_t>(alternatives.vertexCount);
    const int64_t length = alternatives.length;
    torch::Tensor spirals = torch::empty({batch, vertices * length}, torch::kInt64);
    int64_t* out = spirals.data_ptr<int64_t>();
    for (int64_t b = 0; b < batch; ++b) {
      const uint64_t levelKey = mixed(keys[b] ^ mixed(level + 0x100));
      for (int64_t v = 0; v < vertices; ++v, out += length) {
        const auto choices = static_cast<uint64_t>(alternatives.choiceCount[v]);
        const int choice = static_cast<int>(mixed(levelKey ^ static_cast<uint64_t>(v)) % choices);
        const int32_t* source = alternatives.spiral(static_cast<size_t>(v), choice);
        for (int64_t l = 0; l < length; ++l) out[l] = source[l];
      }
    }
    result.push_back(spirals);
  }
  return result;
}

}  // namespace n3dmm
