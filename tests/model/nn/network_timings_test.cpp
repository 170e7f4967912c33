#include "model/nn/network_timings.h"

#include <gtest/gtest.h>

#include <vector>

#include "model/geometry/mesh_hierarchy.h"
#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

TEST(NetworkTimings, MeasuresWithoutChangingTheNetworkOrThreadCount) {
  Architecture a;
  a.preset = "custom";
  a.factors = {4};
  a.encoderFilters = {8};
  a.decoderFilters = {8, 8};
  a.hops = {1, 1};
  a.dilation = {1, 1};
  a.latentSize = 4;
  const MeshHierarchy hierarchy = buildMeshHierarchy(testing::sphereMesh(8, 12, 1.0f), a.factors);
  SpiralAutoencoder network(a, buildMeshOperators(hierarchy, a));
  std::vector<torch::Tensor> before;
  for (const torch::Tensor& p : network->parameters()) before.push_back(p.detach().clone());
  const int threads = at::get_num_threads();

  NetworkTimingOptions options;
  options.threads = 2;
  options.batchSize = 3;
  options.secondsPerFigure = 0;
  const NetworkTimings timings = measureNetworkTimings(network, options);
  EXPECT_GT(timings.decodeOneMs, 0);
  EXPECT_GT(timings.decodeBatchMsPerMesh, 0);
  EXPECT_GT(timings.trainStepMs, 0);
  EXPECT_EQ(timings.threads, 2);

  EXPECT_EQ(at::get_num_threads(), threads);
  const std::vector<torch::Tensor> after = network->parameters();
  ASSERT_EQ(after.size(), before.size());
  for (size_t i = 0; i < after.size(); ++i) {
    EXPECT_TRUE(torch::equal(after[i], before[i])) << "parameter " << i;
    EXPECT_FALSE(after[i].grad().defined()) << "parameter " << i;
  }
  EXPECT_THROW(measureNetworkTimings(network, NetworkTimingOptions{0, 16, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace n3dmm
