#include "model/geometry/mesh_hierarchy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "model/geometry/hierarchy_spirals.h"
#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

using testing::appendMesh;
using testing::gridIndex;
using testing::gridMesh;
using testing::sphereMesh;

// A head-sized sphere with two small "eyeballs": three components of very different sizes.
Mesh threeComponentHead() {
  Mesh mesh = sphereMesh(40, 64, 90.0f);
  appendMesh(mesh, sphereMesh(8, 12, 12.0f, -30, 20, 85));
  appendMesh(mesh, sphereMesh(8, 12, 12.0f, 30, 20, 85));
  return mesh;
}

std::set<int32_t> labelsOf(const HierarchyLevel& level) {
  return std::set<int32_t>(level.componentOfVertex.begin(), level.componentOfVertex.end());
}

TEST(MeshHierarchy, LevelsKeepAboutAQuarterOfEachComponent) {
  const Mesh mesh = threeComponentHead();
  const MeshHierarchy hierarchy = buildMeshHierarchy(mesh, {4, 4, 4, 4});
  ASSERT_EQ(hierarchy.levels.size(), 5u);
  ASSERT_EQ(hierarchy.componentCount, 3);
  for (size_t level = 1; level < hierarchy.levels.size(); ++level) {
    const HierarchyLevel& fine = hierarchy.levels[level - 1];
    const HierarchyLevel& coarse = hierarchy.levels[level];
    for (int32_t c = 0; c < 3; ++c) {
      const auto fineCount = static_cast<size_t>(std::count(fine.componentOfVertex.begin(), fine.componentOfVertex.end(), c));
      const auto coarseCount =
          static_cast<size_t>(std::count(coarse.componentOfVertex.begin(), coarse.componentOfVertex.end(), c));
      const size_t expected = std::max<size_t>((fineCount + 3) / 4, std::min<size_t>(fineCount, 4));
      EXPECT_EQ(coarseCount, expected) << "level " << level << " component " << c;
    }
    EXPECT_EQ(labelsOf(coarse).size(), 3u) << "a component vanished at level " << level;
    EXPECT_GE(connectedComponents(coarse.mesh.vertexCount(), coarse.mesh.triangles).count, 3);
  }
  // The coarsest level still has triangles for the eyeballs (4 vertices: a tetrahedron-like patch).
  const HierarchyLevel& coarsest = hierarchy.levels.back();
  std::set<int32_t> componentsWithTriangles;
  for (const Triangle& t : coarsest.mesh.triangles) componentsWithTriangles.insert(coarsest.componentOfVertex[t[0]]);
  EXPECT_EQ(componentsWithTriangles.size(), 3u);
}

TEST(MeshHierarchy, DownSamplingSelectsKeptVerticesAndUpSamplingIsBarycentric) {
  const Mesh mesh = threeComponentHead();
  const MeshHierarchy hierarchy = buildMeshHierarchy(mesh, {4, 4, 4});
  for (size_t i = 0; i < hierarchy.down.size(); ++i) {
    const SparseMatrix& d = hierarchy.down[i];
    const SparseMatrix& u = hierarchy.up[i];
    const HierarchyLevel& fine = hierarchy.levels[i];
    const HierarchyLevel& coarse = hierarchy.levels[i + 1];
    ASSERT_EQ(d.rows, coarse.mesh.vertexCount());
    ASSERT_EQ(d.cols, fine.mesh.vertexCount());
    for (size_t r = 0; r < d.rows; ++r) {
      ASSERT_EQ(d.rowStart[r + 1] - d.rowStart[r], 1) << "D row " << r << " is not one-hot";
      EXPECT_EQ(d.values[d.rowStart[r]], 1.0f);
      EXPECT_EQ(d.columns[d.rowStart[r]], hierarchy.keptVertices[i][r]);
      if (r > 0) {
        EXPECT_LT(hierarchy.keptVertices[i][r - 1], hierarchy.keptVertices[i][r]);
      }
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(coarse.mesh.positions[3 * r + c], fine.mesh.positions[3 * hierarchy.keptVertices[i][r] + c]);
      }
    }
    ASSERT_EQ(u.rows, fine.mesh.vertexCount());
    ASSERT_EQ(u.cols, coarse.mesh.vertexCount());
    for (size_t r = 0; r < u.rows; ++r) {
      const int32_t entries = u.rowStart[r + 1] - u.rowStart[r];
      EXPECT_GE(entries, 1);
      EXPECT_LE(entries, 3);
      double sum = 0;
      for (int32_t k = u.rowStart[r]; k < u.rowStart[r + 1]; ++k) {
        EXPECT_GE(u.values[k], 0.0f);
        sum += u.values[k];
        EXPECT_EQ(coarse.componentOfVertex[u.columns[k]], fine.componentOfVertex[r]) << "U row " << r << " crosses parts";
      }
      EXPECT_NEAR(sum, 1.0, 1e-6) << "U row " << r;
    }
  }
}

TEST(MeshHierarchy, KeptVerticesAreCopiedExactlyByUpSampling) {
  const Mesh mesh = threeComponentHead();
  const MeshHierarchy hierarchy = buildMeshHierarchy(mesh, {4});
  const SparseMatrix& u = hierarchy.up[0];
  for (size_t j = 0; j < hierarchy.keptVertices[0].size(); ++j) {
    const int32_t r = hierarchy.keptVertices[0][j];
    ASSERT_EQ(u.rowStart[r + 1] - u.rowStart[r], 1);
    EXPECT_EQ(u.columns[u.rowStart[r]], static_cast<int32_t>(j));
    EXPECT_EQ(u.values[u.rowStart[r]], 1.0f);
  }
}

TEST(MeshHierarchy, SmoothFieldSurvivesDownThenUp) {
  const Mesh mesh = threeComponentHead();
  const MeshHierarchy hierarchy = buildMeshHierarchy(mesh, {4});
  const size_t fineCount = mesh.vertexCount();
  std::vector<float> field(fineCount);
  float low = 1e30f, high = -1e30f;
  for (size_t v = 0; v < fineCount; ++v) {
    const float x = mesh.positions[3 * v], y = mesh.positions[3 * v + 1], z = mesh.positions[3 * v + 2];
    field[v] = std::sin(x / 40.0f) + std::cos(y / 50.0f) + 0.01f * z;
    low = std::min(low, field[v]);
    high = std::max(high, field[v]);
  }
  std::vector<float> coarse(hierarchy.down[0].rows), back(fineCount);
  hierarchy.down[0].multiply(field.data(), 1, coarse.data());
  hierarchy.up[0].multiply(coarse.data(), 1, back.data());
  double meanError = 0, maxError = 0;
  for (size_t v = 0; v < fineCount; ++v) {
    const double e = std::abs(back[v] - field[v]);
    meanError += e / static_cast<double>(fineCount);
    maxError = std::max(maxError, e);
  }
  EXPECT_LT(meanError, 0.01 * (high - low));
  EXPECT_LT(maxError, 0.1 * (high - low));
}

TEST(MeshHierarchy, CoarseTrianglesAreValidAndDistinct) {
  const Mesh mesh = threeComponentHead();
  const MeshHierarchy hierarchy = buildMeshHierarchy(mesh, {4, 4, 4, 4});
  for (size_t level = 1; level < hierarchy.levels.size(); ++level) {
    const Mesh& coarse = hierarchy.levels[level].mesh;
    std::set<std::array<int32_t, 3>> seen;
    for (const Triangle& t : coarse.triangles) {
      for (int32_t v : t) {
        ASSERT_GE(v, 0);
        ASSERT_LT(static_cast<size_t>(v), coarse.vertexCount());
      }
      EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
      std::array<int32_t, 3> sorted = t;
      std::sort(sorted.begin(), sorted.end());
      EXPECT_TRUE(seen.insert(sorted).second) << "duplicate triangle at level " << level;
    }
  }
}

TEST(MeshHierarchy, CoarseLevelsKeepOutwardOrientation) {
  const Mesh mesh = sphereMesh(30, 48, 80.0f);
  const MeshHierarchy hierarchy = buildMeshHierarchy(mesh, {4, 4});
  for (size_t level = 1; level < hierarchy.levels.size(); ++level) {
    const Mesh& m = hierarchy.levels[level].mesh;
    size_t outward = 0;
    for (const Triangle& t : m.triangles) {
      float p[3][3];
      for (int k = 0; k < 3; ++k) {
        for (int c = 0; c < 3; ++c) p[k][c] = m.positions[3 * t[k] + c];
      }
      const float e1[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
      const float e2[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
      const float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
      const float centre[3] = {(p[0][0] + p[1][0] + p[2][0]) / 3, (p[0][1] + p[1][1] + p[2][1]) / 3,
                               (p[0][2] + p[1][2] + p[2][2]) / 3};
      outward += n[0] * centre[0] + n[1] * centre[1] + n[2] * centre[2] > 0;
    }
    EXPECT_EQ(outward, m.triangleCount()) << "level " << level << " has inward (flipped) triangles";
    // A closed sphere stays closed: every edge in exactly two triangles (V - E + F = 2).
    std::set<std::pair<int32_t, int32_t>> edges;
    for (const Triangle& t : m.triangles) {
      for (int k = 0; k < 3; ++k) edges.insert({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
    }
    EXPECT_EQ(static_cast<long>(m.vertexCount()) - static_cast<long>(edges.size()) + static_cast<long>(m.triangleCount()), 2);
  }
}

TEST(MeshHierarchy, SurfacesOfCoarseLevelsAreTheirTrianglesOverTheTemplatesVertices) {
  const Mesh mesh = threeComponentHead();
  const MeshHierarchy hierarchy = buildMeshHierarchy(mesh, {4, 4, 4});
  EXPECT_EQ(surfaceAtLevel(hierarchy, 0), mesh.triangles);
  for (size_t level = 1; level < hierarchy.levels.size(); ++level) {
    const Mesh& coarse = hierarchy.levels[level].mesh;
    const std::vector<Triangle> surface = surfaceAtLevel(hierarchy, level);
    ASSERT_EQ(surface.size(), coarse.triangles.size()) << level;
    // Each corner is the template vertex the coarse vertex was kept from: the same position, bit for bit.
    for (size_t t = 0; t < surface.size(); ++t) {
      for (int corner = 0; corner < 3; ++corner) {
        const auto templateVertex = static_cast<size_t>(surface[t][corner]);
        const auto coarseVertex = static_cast<size_t>(coarse.triangles[t][corner]);
        ASSERT_LT(templateVertex, mesh.vertexCount());
        for (int axis = 0; axis < 3; ++axis) {
          ASSERT_EQ(mesh.positions[3 * templateVertex + axis], coarse.positions[3 * coarseVertex + axis])
              << "level " << level << " triangle " << t;
        }
      }
    }
  }
  EXPECT_THROW(surfaceAtLevel(hierarchy, hierarchy.levels.size()), std::out_of_range);

  // The lighter surface is the finest level within the budget, and none when the template is within it.
  const size_t level2 = hierarchy.levels[2].mesh.triangles.size();
  ASSERT_LT(level2, hierarchy.levels[1].mesh.triangles.size());
  EXPECT_EQ(lighterSurface(hierarchy, level2), surfaceAtLevel(hierarchy, 2));
  EXPECT_EQ(lighterSurface(hierarchy, hierarchy.levels[1].mesh.triangles.size()), surfaceAtLevel(hierarchy, 1));
  EXPECT_TRUE(lighterSurface(hierarchy, mesh.triangles.size()).empty());
  EXPECT_TRUE(lighterSurface(hierarchy, 3).empty());
}

TEST(MeshHierarchy, SameTemplateGivesBitIdenticalHierarchy) {
  const Mesh mesh = threeComponentHead();
  const MeshHierarchy a = buildMeshHierarchy(mesh, {4, 4, 4, 4});
  const MeshHierarchy b = buildMeshHierarchy(mesh, {4, 4, 4, 4});
  ASSERT_EQ(a.levels.size(), b.levels.size());
  for (size_t i = 0; i < a.levels.size(); ++i) {
    EXPECT_EQ(a.levels[i].mesh.positions, b.levels[i].mesh.positions);
    EXPECT_EQ(a.levels[i].mesh.triangles, b.levels[i].mesh.triangles);
  }
  for (size_t i = 0; i < a.up.size(); ++i) {
    EXPECT_EQ(a.keptVertices[i], b.keptVertices[i]);
    EXPECT_EQ(a.up[i].columns, b.up[i].columns);
    EXPECT_EQ(a.up[i].values, b.up[i].values);
    EXPECT_EQ(a.up[i].rowStart, b.up[i].rowStart);
  }
}

TEST(MeshHierarchy, NonManifoldOpenTemplateWithUnreferencedVertexKeepsEveryTriangle) {
  // An open grid (boundary), a fin on one interior edge (an edge in three triangles), a separate sphere
  // and a vertex used by no triangle.
  Mesh mesh = gridMesh(24, 24, 4.0f);
  const int32_t finTip = static_cast<int32_t>(mesh.vertexCount());
  mesh.positions.insert(mesh.positions.end(), {46.0f, 46.0f, 8.0f});
  mesh.triangles.push_back({gridIndex(11, 11, 24), gridIndex(12, 12, 24), finTip});
  appendMesh(mesh, sphereMesh(10, 12, 6.0f, 150, 40, 0));
  const int32_t lonely = static_cast<int32_t>(mesh.vertexCount());
  mesh.positions.insert(mesh.positions.end(), {-30.0f, -30.0f, 0.0f});

  const MeshHierarchy hierarchy = buildMeshHierarchy(mesh, {4, 4, 4});
  EXPECT_EQ(hierarchy.levels[0].mesh.triangles, mesh.triangles) << "the template's connectivity must be used as is";
  // The lonely vertex is its own component and survives every level, mapped to itself.
  int32_t index = lonely;
  for (size_t i = 0; i < hierarchy.keptVertices.size(); ++i) {
    const auto& kept = hierarchy.keptVertices[i];
    const auto found = std::find(kept.begin(), kept.end(), index);
    ASSERT_NE(found, kept.end()) << "unreferenced vertex lost at level " << i + 1;
    index = static_cast<int32_t>(found - kept.begin());
  }
  for (size_t level = 0; level < hierarchy.levels.size(); ++level) {
    EXPECT_EQ(labelsOf(hierarchy.levels[level]).size(), 3u) << "level " << level;
  }
  // Spirals on every level cover every vertex's one-ring.
  const std::vector<SpiralSet> spirals = buildHierarchySpirals(hierarchy, {{1}, {1}, {}});
  ASSERT_EQ(spirals.size(), hierarchy.levels.size());
  for (size_t level = 0; level < spirals.size(); ++level) {
    EXPECT_EQ(spirals[level].vertexCount, hierarchy.levels[level].mesh.vertexCount());
    EXPECT_GE(spirals[level].length, 1);
  }
}

TEST(MeshHierarchy, HierarchySpiralReferencesFollowTheTemplateReference) {
  const Mesh mesh = threeComponentHead();
  const MeshHierarchy hierarchy = buildMeshHierarchy(mesh, {4, 4});
  HierarchySpiralOptions options;
  options.hops = {2, 1, 1};
  options.dilation = {1};
  const std::vector<SpiralSet> spirals = buildHierarchySpirals(hierarchy, options);
  ASSERT_EQ(spirals.size(), 3u);
  for (size_t level = 1; level < spirals.size(); ++level) {
    for (size_t c = 0; c < 3; ++c) {
      const int32_t base = spirals[0].references[c];
      const int32_t here = spirals[level].references[c];
      double distance = 0;
      for (int k = 0; k < 3; ++k) {
        const double d = hierarchy.levels[level].mesh.positions[3 * here + k] - mesh.positions[3 * base + k];
        distance += d * d;
      }
      EXPECT_LT(std::sqrt(distance), 40.0) << "level " << level << " component " << c;
    }
  }
  options.hops = {1, 1};
  EXPECT_THROW(buildHierarchySpirals(hierarchy, options), std::invalid_argument);
}

TEST(MeshHierarchy, RefusesBadFactorsAndBrokenTriangles) {
  Mesh mesh = gridMesh(4, 4);
  EXPECT_THROW(buildMeshHierarchy(mesh, {0}), std::invalid_argument);
  Mesh outOfRange = mesh;
  outOfRange.triangles.push_back({0, 1, 99});
  EXPECT_THROW(buildMeshHierarchy(outOfRange, {4}), std::invalid_argument);
  Mesh repeated = mesh;
  repeated.triangles.push_back({0, 1, 1});
  EXPECT_THROW(buildMeshHierarchy(repeated, {4}), std::invalid_argument);
}

}  // namespace
}  // namespace n3dmm
