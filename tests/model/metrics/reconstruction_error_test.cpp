#include "model/metrics/reconstruction_error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace n3dmm {
namespace {

TEST(ReconstructionError, EuclideanPerVertexStatistics) {
  // Two meshes of two vertices; distances 3-4-5 triangles and axis offsets: 5, 0 | 1, 2.
  const std::vector<float> truth = {0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0, 0};
  const std::vector<float> reconstruction = {3, 4, 0, 1, 1, 1, 1, 0, 0, 0, 0, 2};
  const ReconstructionErrors e = reconstructionErrors(truth.data(), reconstruction.data(), 2, 2);
  EXPECT_DOUBLE_EQ(e.mean, 2.0);
  EXPECT_NEAR(e.std, std::sqrt((9.0 + 4.0 + 1.0 + 0.0) / 4.0), 1e-12);
  EXPECT_DOUBLE_EQ(e.median, 1.5);
  EXPECT_EQ(e.perSample, (std::vector<float>{2.5f, 1.5f}));
  EXPECT_EQ(e.perVertexMean, (std::vector<float>{3.0f, 1.0f}));
}

TEST(ReconstructionError, IdenticalMeshesHaveZeroError) {
  const std::vector<float> mesh = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  const ReconstructionErrors e = reconstructionErrors(mesh.data(), mesh.data(), 1, 3);
  EXPECT_EQ(e.mean, 0.0);
  EXPECT_EQ(e.median, 0.0);
  EXPECT_EQ(e.perSample, (std::vector<float>{0.0f}));
}

TEST(ReconstructionError, OddCountMedianIsTheMiddleDistance) {
  const std::vector<float> truth(9, 0.0f);
  const std::vector<float> reconstruction = {1, 0, 0, 0, 7, 0, 0, 0, 2};
  EXPECT_DOUBLE_EQ(reconstructionErrors(truth.data(), reconstruction.data(), 1, 3).median, 2.0);
}

}  // namespace
}  // namespace n3dmm
