#pragma once
// Data and a network small enough to train in a test, shared by the trainer tests.
#include <cmath>
#include <cstdint>
#include <string>

#include "model/core/random.h"
#include "model/data/dataset.h"
#include "model/nn/architecture.h"
#include "tests/model/geometry/test_meshes.h"

namespace n3dmm::testing {

// A head-like sphere with two "eyes" and meshes made from it by smooth, seeded deformations: real meshes
// in correspondence.
inline Dataset smallDataset(size_t trainCount, size_t testCount, uint64_t seed, int rings = 14, int segments = 20) {
  Dataset dataset;
  dataset.templateMesh = sphereMesh(rings, segments, 50.0f);
  appendMesh(dataset.templateMesh, sphereMesh(6, 8, 6.0f, -18, 10, 46));
  appendMesh(dataset.templateMesh, sphereMesh(6, 8, 6.0f, 18, 10, 46));
  const size_t v = dataset.templateMesh.vertexCount();
  Random random(seed);
  auto fill = [&](MeshSet& set, size_t count, const std::string& prefix) {
    set.count = count;
    set.positions.resize(count * v * 3);
    for (size_t m = 0; m < count; ++m) {
      float* out = set.positions.data() + m * v * 3;
      const double sx = 1 + 0.15 * random.normal(), sy = 1 + 0.15 * random.normal();
      const double bump = 8 * random.normal(), angle = 0.4 * random.uniform();
      for (size_t i = 0; i < v; ++i) {
        const float* p = &dataset.templateMesh.positions[3 * i];
        const double y = p[1] < 0 ? p[1] * std::cos(angle) - p[2] * std::sin(angle) : p[1];
        const double z = p[1] < 0 ? p[1] * std::sin(angle) + p[2] * std::cos(angle) : p[2];
        out[3 * i] = static_cast<float>(sx * p[0]);
        out[3 * i + 1] = static_cast<float>(sy * y);
        out[3 * i + 2] = static_cast<float>(z + bump * std::exp(-(p[0] * p[0] + y * y) / 400.0));
      }
      set.labels.push_back(prefix + std::to_string(m));
    }
  };
  fill(dataset.train, trainCount, "train/");
  fill(dataset.test, testCount, "test/");
  dataset.description = "test spheres";
  return dataset;
}

// Two pooling levels of 16 filters.
inline Architecture tinyArchitecture(int latent = 8) {
  Architecture architecture = Architecture::fromPreset("simple", latent);
  architecture.factors = {4, 4};
  architecture.encoderFilters = {16, 16};
  architecture.decoderFilters = {16, 16, 16};
  architecture.hops = {1, 1, 1};
  architecture.dilation = {1, 1, 1};
  architecture.preset = "custom";
  return architecture;
}

}  // namespace n3dmm::testing
