#include "model/geometry/ray_pick.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "model/core/random.h"
#include "tests/model/geometry/test_meshes.h"
#include "tests/model/core/cpu_time.h"

namespace n3dmm {
namespace {

using testing::appendMesh;
using testing::gridMesh;
using testing::sphereMesh;

std::optional<RayHit> pick(const Mesh& mesh, std::array<float, 3> origin, std::array<float, 3> direction) {
  return pickVertex(mesh.positions.data(), mesh.vertexCount(), mesh.triangles, origin, direction);
}

TEST(RayPick, HitsATriangleFromEitherSideAndMissesBesideIt) {
  Mesh triangle;
  triangle.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  triangle.triangles = {{0, 1, 2}};
  const auto front = pick(triangle, {0.2f, 0.2f, 5}, {0, 0, -1});
  ASSERT_TRUE(front.has_value());
  EXPECT_EQ(front->triangle, 0);
  EXPECT_EQ(front->vertex, 0);
  EXPECT_FLOAT_EQ(front->distance, 5.0f);
  // The back face counts, and the direction need not be of unit length: distances are along the unit ray.
  const auto back = pick(triangle, {0.7f, 0.2f, -2}, {0, 0, 10});
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->vertex, 1);
  EXPECT_FLOAT_EQ(back->distance, 2.0f);
  const auto slanted = pick(triangle, {0.1f - 3, 0.8f, 4}, {3, 0, -4});
  ASSERT_TRUE(slanted.has_value());
  EXPECT_EQ(slanted->vertex, 2);
  EXPECT_NEAR(slanted->distance, 5.0f, 1e-5);

  EXPECT_FALSE(pick(triangle, {0.6f, 0.6f, 5}, {0, 0, -1}).has_value());  // beyond the hypotenuse
  EXPECT_FALSE(pick(triangle, {-0.1f, 0.5f, 5}, {0, 0, -1}).has_value());
  EXPECT_FALSE(pick(triangle, {0.2f, 0.2f, 5}, {0, 0, 1}).has_value());  // pointing away
  EXPECT_FALSE(pick(triangle, {-1, 0.2f, 0}, {1, 0, 0}).has_value());    // in the triangle's plane
  Mesh empty;
  EXPECT_FALSE(pick(empty, {0, 0, 0}, {0, 0, 1}).has_value());
}

TEST(RayPick, TakesTheNearestOfStackedSurfaces) {
  Mesh layers = gridMesh(5, 5);
  Mesh lower = gridMesh(5, 5);
  for (size_t v = 0; v < lower.vertexCount(); ++v) lower.positions[3 * v + 2] = -1.0f;
  appendMesh(layers, lower);
  const auto fromAbove = pick(layers, {1.3f, 2.6f, 3}, {0, 0, -1});
  ASSERT_TRUE(fromAbove.has_value());
  EXPECT_LT(fromAbove->triangle, static_cast<int32_t>(layers.triangles.size() / 2));
  EXPECT_EQ(fromAbove->vertex, testing::gridIndex(1, 3, 5));
  EXPECT_FLOAT_EQ(fromAbove->distance, 3.0f);
  const auto fromBelow = pick(layers, {1.3f, 2.6f, -3}, {0, 0, 1});
  ASSERT_TRUE(fromBelow.has_value());
  EXPECT_GE(fromBelow->triangle, static_cast<int32_t>(layers.triangles.size() / 2));
  EXPECT_EQ(fromBelow->vertex, 25 + testing::gridIndex(1, 3, 5));
  EXPECT_FLOAT_EQ(fromBelow->distance, 2.0f);
  // Between the layers, looking down: the lower one.
  const auto between = pick(layers, {1.3f, 2.6f, -0.5f}, {0, 0, -1});
  ASSERT_TRUE(between.has_value());
  EXPECT_FLOAT_EQ(between->distance, 0.5f);
}

TEST(RayPick, FindsTheVertexUnderARayAimedAtIt) {
  const Mesh sphere = sphereMesh(20, 24, 50.0f);
  Random random(3);
  for (int trial = 0; trial < 50; ++trial) {
    const auto vertex = static_cast<int32_t>(random.below(sphere.vertexCount()));
    const float* p = sphere.positions.data() + 3 * vertex;
    // From a camera outside, aimed a little off the vertex (far less than the shortest edge, 2 mm by the
    // poles).
    const std::array<float, 3> target{p[0] + 0.05f, p[1] - 0.03f, p[2] + 0.02f};
    const std::array<float, 3> camera{3 * p[0] + 10, 3 * p[1] - 8, 3 * p[2] + 5};
    const std::array<float, 3> direction{target[0] - camera[0], target[1] - camera[1], target[2] - camera[2]};
    const auto hit = pick(sphere, camera, direction);
    ASSERT_TRUE(hit.has_value()) << "vertex " << vertex;
    EXPECT_EQ(hit->vertex, vertex);
    // The hit lies on the near side: closer to the camera than the sphere's centre.
    const float centreDistance =
        std::sqrt(camera[0] * camera[0] + camera[1] * camera[1] + camera[2] * camera[2]);
    EXPECT_LT(hit->distance, centreDistance);
  }
}

TEST(RayPick, RefusesADegenerateRayAndCornersOutsideTheVertices) {
  Mesh triangle;
  triangle.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  triangle.triangles = {{0, 1, 2}};
  EXPECT_THROW(pick(triangle, {0, 0, 1}, {0, 0, 0}), std::runtime_error);
  EXPECT_THROW(pick(triangle, {0, 0, 1}, {0, std::nanf(""), -1}), std::runtime_error);
  triangle.triangles = {{0, 1, 3}};
  try {
    pick(triangle, {0.2f, 0.2f, 1}, {0, 0, -1});
    ADD_FAILURE() << "a corner past the vertices was accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), "pickVertex: triangle 0 corner 2 is 3, expected 0 to 2");
  }
  // A degenerate (zero-area) triangle is never hit, and does not hide the one behind it.
  triangle.positions.insert(triangle.positions.end(), {0.2f, 0.2f, 1, 0.2f, 0.2f, 1, 0.2f, 0.2f, 1});
  triangle.triangles = {{3, 4, 5}, {0, 1, 2}};
  const auto hit = pick(triangle, {0.2f, 0.2f, 2}, {0, 0, -1});
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->triangle, 1);
}

TEST(RayPick, TenThousandTrianglesTakeWellUnderHalfAMillisecond) {
  const Mesh sphere = sphereMesh(71, 72, 90.0f);
  ASSERT_GT(sphere.triangleCount(), 10000u);
  Random random(7);
  const int picks = 200;
  int hits = 0;
  const double start = n3dmm::testing::threadCpuSeconds();  // CPU time: load elsewhere does not inflate it
  for (int i = 0; i < picks; ++i) {
    const std::array<float, 3> target{static_cast<float>(random.uniform(-60, 60)),
                                      static_cast<float>(random.uniform(-60, 60)), 0};
    hits += pick(sphere, {0, 0, 400}, {target[0], target[1], -400}).has_value() ? 1 : 0;
  }
  const double milliseconds = 1000 * (n3dmm::testing::threadCpuSeconds() - start) / picks;
  std::printf("[ ray pick ] %zu triangles: %.3f ms per pick\n", sphere.triangleCount(), milliseconds);
  RecordProperty("pick_microseconds", static_cast<int>(milliseconds * 1000));
  EXPECT_EQ(hits, picks);
  EXPECT_LT(milliseconds, 0.5);
}

}  // namespace
}  // namespace n3dmm
