#include "model/geometry/vertex_normals.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include "model/geometry/mesh.h"
#include "tests/model/core/cpu_time.h"

namespace n3dmm {
namespace {

// An icosphere: the icosahedron's faces split into four per level, new vertices pushed onto the sphere.
// Counter-clockwise seen from outside.
Mesh makeIcosphere(float radius, int levels) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<std::array<float, 3>> vertices = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                                {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                                {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Triangle> triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                     {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                     {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                     {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int32_t, int32_t>, int32_t> midpoints;
    auto midpoint = [&](int32_t a, int32_t b) {
      const auto key = std::minmax(a, b);
      auto found = midpoints.find(key);
      if (found != midpoints.end()) return found->second;
      vertices.push_back({0.5f * (vertices[a][0] + vertices[b][0]), 0.5f * (vertices[a][1] + vertices[b][1]),
                          0.5f * (vertices[a][2] + vertices[b][2])});
      const int32_t index = static_cast<int32_t>(vertices.size() - 1);
      midpoints.emplace(key, index);
      return index;
    };
    std::vector<Triangle> finer;
    for (const Triangle& triangle : triangles) {
      const int32_t ab = midpoint(triangle[0], triangle[1]);
      const int32_t bc = midpoint(triangle[1], triangle[2]);
      const int32_t ca = midpoint(triangle[2], triangle[0]);
      finer.push_back({triangle[0], ab, ca});
      finer.push_back({triangle[1], bc, ab});
      finer.push_back({triangle[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    triangles = std::move(finer);
  }
  Mesh mesh;
  for (const auto& vertex : vertices) {
    const float length = std::sqrt(vertex[0] * vertex[0] + vertex[1] * vertex[1] + vertex[2] * vertex[2]);
    for (int c = 0; c < 3; ++c) mesh.positions.push_back(radius * vertex[c] / length);
  }
  mesh.triangles = std::move(triangles);
  return mesh;
}

// A flat grid in the z = 0 plane, counter-clockwise seen from +z, with uneven spacing so that triangle
// areas differ.
Mesh makeGrid(int columns, int rows) {
  Mesh mesh;
  for (int row = 0; row <= rows; ++row) {
    for (int column = 0; column <= columns; ++column) {
      const float x = static_cast<float>(column) + 0.3f * static_cast<float>(column % 3);
      const float y = static_cast<float>(row) * 0.7f + 0.2f * static_cast<float>(row % 2);
      mesh.positions.insert(mesh.positions.end(), {x, y, 0.0f});
    }
  }
  for (int row = 0; row < rows; ++row) {
    for (int column = 0; column < columns; ++column) {
      const int a = row * (columns + 1) + column;
      const int b = a + 1, c = a + columns + 1, d = c + 1;
      mesh.triangles.push_back({a, b, d});
      mesh.triangles.push_back({a, d, c});
    }
  }
  return mesh;
}

TEST(VertexNormalsTest, SphereNormalsPointRadiallyOutward) {
  const float radius = 2.5f;
  const Mesh sphere = makeIcosphere(radius, 3);
  ASSERT_EQ(sphere.vertexCount(), 642u);
  const std::vector<float> normals = computeVertexNormals(sphere);
  ASSERT_EQ(normals.size(), sphere.positions.size());
  for (size_t v = 0; v < sphere.vertexCount(); ++v) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(normals[3 * v + c], sphere.positions[3 * v + c] / radius, 1e-2)
          << "vertex " << v << " axis " << c;
    }
  }
}

TEST(VertexNormalsTest, FlatGridNormalsArePlusZAndUnitLength) {
  const Mesh grid = makeGrid(9, 7);
  const std::vector<float> normals = computeVertexNormals(grid);
  for (size_t v = 0; v < grid.vertexCount(); ++v) {
    EXPECT_NEAR(normals[3 * v + 0], 0.0f, 1e-6f) << "vertex " << v;
    EXPECT_NEAR(normals[3 * v + 1], 0.0f, 1e-6f) << "vertex " << v;
    EXPECT_NEAR(normals[3 * v + 2], 1.0f, 1e-6f) << "vertex " << v;
  }
}

TEST(VertexNormalsTest, NormalsAreUnitLength) {
  Mesh sphere = makeIcosphere(1.0f, 1);
  // Squash it so that the unnormalised sums are far from unit length.
  for (size_t v = 0; v < sphere.vertexCount(); ++v) sphere.positions[3 * v + 1] *= 0.2f;
  const std::vector<float> normals = computeVertexNormals(sphere);
  for (size_t v = 0; v < sphere.vertexCount(); ++v) {
    const float length = std::sqrt(normals[3 * v] * normals[3 * v] + normals[3 * v + 1] * normals[3 * v + 1] +
                                   normals[3 * v + 2] * normals[3 * v + 2]);
    EXPECT_NEAR(length, 1.0f, 1e-5f) << "vertex " << v;
  }
}

TEST(VertexNormalsTest, LargerTrianglesWeighMore) {
  // Vertex 0 is shared by a large triangle in the z = 0 plane (normal +z, doubled area 16) and a small
  // one in the x = 0 plane (normal +x, doubled area 1): the result is the normalised area-weighted sum.
  Mesh mesh;
  mesh.positions = {0, 0, 0, 4, 0, 0, 0, 4, 0, 0, 1, 0, 0, 0, 1};
  mesh.triangles = {{0, 1, 2}, {0, 3, 4}};
  const std::vector<float> normals = computeVertexNormals(mesh);
  const float length = std::sqrt(16.0f * 16.0f + 1.0f);
  EXPECT_NEAR(normals[0], 1.0f / length, 1e-6f);
  EXPECT_NEAR(normals[1], 0.0f, 1e-6f);
  EXPECT_NEAR(normals[2], 16.0f / length, 1e-6f);
}

TEST(VertexNormalsTest, UnusedAndDegenerateVerticesGetPlusZ) {
  Mesh mesh;
  // Vertices 0-2 form a zero-area triangle (collinear), vertex 3 is in no triangle.
  mesh.positions = {0, 0, 0, 1, 1, 1, 2, 2, 2, 5, 5, 5};
  mesh.triangles = {{0, 1, 2}};
  const std::vector<float> normals = computeVertexNormals(mesh);
  for (size_t v = 0; v < 4; ++v) {
    EXPECT_EQ(normals[3 * v + 0], 0.0f) << "vertex " << v;
    EXPECT_EQ(normals[3 * v + 1], 0.0f) << "vertex " << v;
    EXPECT_EQ(normals[3 * v + 2], 1.0f) << "vertex " << v;
  }
}

TEST(VertexNormalsTest, OutOfRangeIndexThrowsNamingTheTriangle) {
  Mesh mesh;
  mesh.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  try {
    computeVertexNormals(mesh);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("triangle 1"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("3"), std::string::npos) << error.what();
  }
  mesh.triangles = {{0, -1, 2}};
  EXPECT_THROW(computeVertexNormals(mesh), std::runtime_error);
}

TEST(VertexNormalsTest, FiveThousandVerticesTakeWellUnderAMillisecond) {
  // The explorer recomputes normals after every decode of a ~5,000-vertex face; the target is 0.2 ms.
  // The bound is loose and on this thread's CPU time, which load elsewhere does not inflate; the median
  // resists cache effects.
  const Mesh grid = makeGrid(70, 70);
  ASSERT_EQ(grid.vertexCount(), 5041u);
  std::vector<float> normals(grid.positions.size());
  std::vector<double> seconds;
  for (int run = 0; run < 41; ++run) {
    const double start = n3dmm::testing::threadCpuSeconds();
    computeVertexNormals(grid.positions.data(), grid.vertexCount(), grid.triangles, normals.data());
    seconds.push_back(n3dmm::testing::threadCpuSeconds() - start);
  }
  std::nth_element(seconds.begin(), seconds.begin() + 20, seconds.end());
  const double median = seconds[20];
  RecordProperty("median_microseconds", static_cast<int>(median * 1e6));
  EXPECT_LT(median, 1e-3) << "median " << median * 1e6 << " us";
  EXPECT_EQ(normals[2], 1.0f);
}

}  // namespace
}  // namespace n3dmm
