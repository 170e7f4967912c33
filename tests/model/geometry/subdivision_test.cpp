#include "model/geometry/subdivision.h"

#include <gtest/gtest.h>

#include <set>

#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

TEST(Subdivision, MidpointSplitsEveryTriangleIntoFour) {
  const Mesh mesh = testing::sphereMesh(8, 10, 5.0f);
  std::set<std::pair<int32_t, int32_t>> edges;
  for (const Triangle& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) edges.insert({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
  }
  const Mesh fine = subdivideMidpoint(mesh);
  EXPECT_EQ(fine.vertexCount(), mesh.vertexCount() + edges.size());
  EXPECT_EQ(fine.triangleCount(), 4 * mesh.triangleCount());
  for (size_t i = 0; i < mesh.positions.size(); ++i) EXPECT_EQ(fine.positions[i], mesh.positions[i]);
  // Still a closed surface: Euler characteristic 2, every directed edge used once.
  std::set<std::pair<int32_t, int32_t>> directed;
  for (const Triangle& t : fine.triangles) {
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(directed.insert({t[k], t[(k + 1) % 3]}).second);
  }
  EXPECT_EQ(static_cast<long>(fine.vertexCount()) - static_cast<long>(directed.size() / 2) +
                static_cast<long>(fine.triangleCount()),
            2);
  // The first triangle's corner triangle keeps the corner and the two adjacent midpoints.
  const Triangle& corner = fine.triangles[0];
  EXPECT_EQ(corner[0], mesh.triangles[0][0]);
  for (int c = 0; c < 3; ++c) {
    EXPECT_FLOAT_EQ(fine.positions[3 * corner[1] + c],
                    0.5f * (mesh.positions[3 * mesh.triangles[0][0] + c] + mesh.positions[3 * mesh.triangles[0][1] + c]));
  }
}

}  // namespace
}  // namespace n3dmm
