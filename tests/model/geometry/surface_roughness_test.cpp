// GCC 12 reports a false -Wstringop-overflow inside std::vector<float> copies here (GCC bug 106199).
#pragma GCC diagnostic ignored "-Wstringop-overflow"

#include "model/geometry/surface_roughness.h"

#include <gtest/gtest.h>

#include "model/core/random.h"
#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

using testing::gridMesh;
using testing::sphereMesh;

TEST(SurfaceRoughnessTest, InteriorOfAFlatGridIsSmoothAndNoiseRaisesRoughness) {
  // A 3x3 grid: only the centre vertex is interior, and its Laplacian is zero on the plane.
  Mesh grid = gridMesh(3, 3);
  const SurfaceRoughness roughness(grid);
  ASSERT_EQ(roughness.vertexCount(), 9u);
  const double flat = roughness.of(grid.positions.data());
  // Lifting the centre by h moves it h off its neighbours' mean, while each of its 6 neighbours' means
  // moves by h/(neighbour count).
  Mesh lifted = grid;
  lifted.positions[3 * 4 + 2] = 1.0f;
  EXPECT_GT(roughness.of(lifted.positions.data()), flat + 1.0 / 9 - 1e-9);

  // Noise on a fine sphere: the rougher the noise, the rougher the surface.
  Mesh sphere = sphereMesh(30, 40, 50.0f);
  const SurfaceRoughness onSphere(sphere);
  const double smooth = onSphere.of(sphere.positions.data());
  Random random(3);
  std::vector<float> noisy = sphere.positions, noisier = sphere.positions;
  for (size_t i = 0; i < noisy.size(); ++i) {
    const double n = random.normal();
    noisy[i] += static_cast<float>(0.05 * n);
    noisier[i] += static_cast<float>(0.2 * n);
  }
  EXPECT_LT(smooth, onSphere.of(noisy.data()));
  EXPECT_LT(onSphere.of(noisy.data()), onSphere.of(noisier.data()));
}

TEST(SurfaceRoughnessTest, ScalesWithTheMeshAndAveragesOverMeshes) {
  const Mesh sphere = sphereMesh(12, 16, 10.0f);
  const SurfaceRoughness roughness(sphere);
  std::vector<float> doubled = sphere.positions;
  for (float& x : doubled) x *= 2;
  const double one = roughness.of(sphere.positions.data());
  EXPECT_GT(one, 0);
  EXPECT_NEAR(roughness.of(doubled.data()), 2 * one, 1e-5 * one);
  std::vector<float> both = sphere.positions;
  both.insert(both.end(), doubled.begin(), doubled.end());
  EXPECT_NEAR(roughness.meanOf(both.data(), 2), 1.5 * one, 1e-5 * one);
  EXPECT_EQ(roughness.meanOf(both.data(), 0), 0);
}

TEST(SurfaceRoughnessTest, VerticesOfNoTriangleDoNotCountAndBadTrianglesAreRefused) {
  Mesh grid = gridMesh(3, 3);
  const double alone = SurfaceRoughness(grid).of(grid.positions.data());
  Mesh withStray = grid;
  withStray.positions.insert(withStray.positions.end(), {100.0f, 100.0f, 100.0f});
  EXPECT_DOUBLE_EQ(SurfaceRoughness(withStray).of(withStray.positions.data()), alone);
  Mesh broken = grid;
  broken.triangles.push_back({0, 1, 9});
  EXPECT_THROW(SurfaceRoughness{broken}, std::invalid_argument);
}

}  // namespace
}  // namespace n3dmm
