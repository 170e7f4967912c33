#include "model/geometry/spiral_ordering.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "tests/model/geometry/test_meshes.h"

namespace n3dmm {
namespace {

using testing::appendMesh;
using testing::gridIndex;
using testing::gridMesh;
using testing::sphereMesh;

std::set<int32_t> oneRing(const Mesh& mesh, int32_t v) {
  std::set<int32_t> ring;
  for (const Triangle& t : mesh.triangles) {
    if (t[0] == v || t[1] == v || t[2] == v) {
      for (int32_t w : t) {
        if (w != v) ring.insert(w);
      }
    }
  }
  return ring;
}

// Shortest edge-length distances from a source, by repeated relaxation (independent of the library's Dijkstra).
std::vector<double> distancesFrom(const Mesh& mesh, int32_t source) {
  std::vector<double> d(mesh.vertexCount(), std::numeric_limits<double>::infinity());
  d[source] = 0;
  auto length = [&](int32_t a, int32_t b) {
    double s = 0;
    for (int c = 0; c < 3; ++c) {
      const double x = mesh.positions[3 * a + c] - mesh.positions[3 * b + c];
      s += x * x;
    }
    return std::sqrt(s);
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (const Triangle& t : mesh.triangles) {
      for (int k = 0; k < 3; ++k) {
        for (int m = 0; m < 3; ++m) {
          if (k == m) continue;
          const double candidate = d[t[k]] + length(t[k], t[m]);
          if (candidate < d[t[m]] - 1e-12) {
            d[t[m]] = candidate;
            changed = true;
          }
        }
      }
    }
  }
  return d;
}

std::vector<int32_t> spiralOf(const SpiralSet& set, int32_t v) {
  return std::vector<int32_t>(set.spiral(v), set.spiral(v) + set.length);
}

SpiralSet spiralsWithLength(const Mesh& mesh, int hops, int length, std::vector<int32_t> references = {}) {
  SpiralOptions options;
  options.hops = hops;
  options.length = length;
  options.references = std::move(references);
  return buildSpirals(mesh, options);
}

TEST(SpiralOrdering, EverySpiralStartsAtItsVertex) {
  const Mesh mesh = sphereMesh(12, 16, 50.0f);
  const SpiralSet set = spiralsWithLength(mesh, 2, 0);
  for (size_t v = 0; v < mesh.vertexCount(); ++v) EXPECT_EQ(set.spiral(v)[0], static_cast<int32_t>(v));
}

TEST(SpiralOrdering, FirstRingIsExactlyTheOneRing) {
  Mesh mesh = gridMesh(9, 7);
  appendMesh(mesh, sphereMesh(6, 8, 3.0f, 20, 0, 0));
  const SpiralSet set = spiralsWithLength(mesh, 1, 32);
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    const std::set<int32_t> expected = oneRing(mesh, static_cast<int32_t>(v));
    std::vector<int32_t> found;
    for (int k = 1; k < set.length; ++k) {
      if (set.spiral(v)[k] != set.paddingIndex()) found.push_back(set.spiral(v)[k]);
    }
    EXPECT_EQ(found.size(), expected.size()) << "vertex " << v << " lists a neighbour twice or misses one";
    EXPECT_EQ(std::set<int32_t>(found.begin(), found.end()), expected) << "vertex " << v;
  }
}

TEST(SpiralOrdering, RegularGridFollowsTheRasterLikeOrder) {
  // Reference at the left end of the middle row: the spiral of an interior vertex on that row starts
  // at its west neighbour and turns counter-clockwise: W, SW, S, E, NE, N.
  const int columns = 9, rows = 7;
  const Mesh mesh = gridMesh(columns, rows);
  const int32_t reference = gridIndex(0, 3, columns);
  const SpiralSet set = spiralsWithLength(mesh, 1, 7, {reference});
  auto g = [&](int i, int j) { return gridIndex(i, j, columns); };
  EXPECT_EQ(spiralOf(set, g(4, 3)), (std::vector<int32_t>{g(4, 3), g(3, 3), g(3, 2), g(4, 2), g(5, 3), g(5, 4), g(4, 4)}));
  EXPECT_EQ(spiralOf(set, g(6, 3)), (std::vector<int32_t>{g(6, 3), g(5, 3), g(5, 2), g(6, 2), g(7, 3), g(7, 4), g(6, 4)}));
}

TEST(SpiralOrdering, BoundaryVertexWalksBothWaysWithAPaddingSlot) {
  // Bottom-row vertex (4,0): its counter-clockwise fan is E, NE, N, W (open). Starting at W (toward the
  // reference at the left) the walk hits the boundary at once, leaves a padding slot and resumes at E.
  const int columns = 9, rows = 7;
  const Mesh mesh = gridMesh(columns, rows);
  auto g = [&](int i, int j) { return gridIndex(i, j, columns); };
  const SpiralSet set = spiralsWithLength(mesh, 1, 8, {g(0, 0)});
  const int32_t pad = set.paddingIndex();
  EXPECT_EQ(spiralOf(set, g(4, 0)), (std::vector<int32_t>{g(4, 0), g(3, 0), pad, g(5, 0), g(5, 1), g(4, 1), pad, pad}));
  // A top-row vertex whose start lies inside its fan: the part after the start, padding, then the part before.
  const SpiralSet fromBelow = spiralsWithLength(mesh, 1, 8, {g(4, 0)});
  // (4,6): fan W, SW, S, E; the reference (4,0) lies straight below, so the start is S.
  EXPECT_EQ(spiralOf(fromBelow, g(4, 6)), (std::vector<int32_t>{g(4, 6), g(4, 5), g(5, 6), pad, g(3, 6), g(3, 5), pad, pad}));
}

TEST(SpiralOrdering, RingsTurnCounterClockwise) {
  const int columns = 15, rows = 15;
  const Mesh mesh = gridMesh(columns, rows);
  const SpiralSet set = spiralsWithLength(mesh, 2, 19, {gridIndex(0, 7, columns)});
  const int32_t centre = gridIndex(7, 7, columns);
  const std::vector<int32_t> spiral = spiralOf(set, centre);
  ASSERT_EQ(spiral.size(), 1u + 6u + 12u);
  auto angleOf = [&](int32_t w) {
    return std::atan2(mesh.positions[3 * w + 1] - mesh.positions[3 * centre + 1],
                      mesh.positions[3 * w] - mesh.positions[3 * centre]);
  };
  for (auto [begin, end] : {std::pair<size_t, size_t>{1, 7}, {7, 19}}) {
    double total = 0;
    for (size_t k = begin; k + 1 < end; ++k) {
      double step = angleOf(spiral[k + 1]) - angleOf(spiral[k]);
      while (step <= 0) step += 2 * M_PI;
      EXPECT_LT(step, M_PI) << "ring step " << k << " goes clockwise";
      total += step;
    }
    EXPECT_LT(total, 2 * M_PI) << "a ring must go around once, counter-clockwise";
  }
  // The second ring holds exactly the vertices two hops away.
  std::set<int32_t> second(spiral.begin() + 7, spiral.end());
  std::set<int32_t> expected;
  for (int32_t w : oneRing(mesh, centre)) {
    for (int32_t x : oneRing(mesh, w)) expected.insert(x);
  }
  for (int32_t w : oneRing(mesh, centre)) expected.erase(w);
  expected.erase(centre);
  EXPECT_EQ(second, expected);
}

TEST(SpiralOrdering, StartsOnTheShortestPathToTheReference) {
  Mesh mesh = sphereMesh(14, 20, 60.0f);
  // Make edge lengths uneven so the shortest path is not just the hop count.
  for (size_t v = 0; v < mesh.vertexCount(); ++v) mesh.positions[3 * v] *= 1.0f + 0.3f * std::sin(0.7f * v);
  const int32_t reference = 17;
  const SpiralSet set = spiralsWithLength(mesh, 1, 0, {reference});
  const std::vector<double> d = distancesFrom(mesh, reference);
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    if (static_cast<int32_t>(v) == reference) continue;
    const int32_t start = set.spiral(v)[1];
    double edge = 0;
    for (int c = 0; c < 3; ++c) {
      const double x = mesh.positions[3 * v + c] - mesh.positions[3 * start + c];
      edge += x * x;
    }
    EXPECT_NEAR(d[start] + std::sqrt(edge), d[v], 1e-4) << "vertex " << v << " starts off the shortest path";
  }
  // The reference itself starts at its nearest neighbour.
  double nearest = std::numeric_limits<double>::infinity();
  int32_t nearestVertex = -1;
  for (int32_t w : oneRing(mesh, reference)) {
    double e = 0;
    for (int c = 0; c < 3; ++c) {
      const double x = mesh.positions[3 * reference + c] - mesh.positions[3 * w + c];
      e += x * x;
    }
    if (e < nearest) {
      nearest = e;
      nearestVertex = w;
    }
  }
  EXPECT_EQ(set.spiral(reference)[1], nearestVertex);
}

TEST(SpiralOrdering, LengthIsMeanPlusTwoStdAndCountsPaddedAndTruncated) {
  const Mesh mesh = gridMesh(6, 5);
  const SpiralSet set = spiralsWithLength(mesh, 1, 0);
  std::vector<double> lengths;
  const SpiralSet wide = spiralsWithLength(mesh, 1, 64);
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    // Natural length: up to the last real vertex (inner padding slots count, trailing padding does not).
    int natural = 0;
    for (int k = 0; k < 64; ++k) {
      if (wide.spiral(v)[k] != wide.paddingIndex()) natural = k + 1;
    }
    lengths.push_back(natural);
  }
  double mean = 0, variance = 0;
  for (double l : lengths) mean += l / lengths.size();
  for (double l : lengths) variance += (l - mean) * (l - mean) / lengths.size();
  EXPECT_NEAR(set.meanNaturalLength, mean, 1e-9);
  EXPECT_EQ(set.length, static_cast<int>(mean + 2 * std::sqrt(variance)));
  size_t padded = 0, truncated = 0;
  for (double l : lengths) {
    padded += l < set.length;
    truncated += l > set.length;
  }
  EXPECT_EQ(set.paddedCount, padded);
  EXPECT_EQ(set.truncatedCount, truncated);
  EXPECT_GT(set.paddedCount, 0u);  // corners of the grid have short spirals
}

TEST(SpiralOrdering, DilationKeepsTheCentreThenEveryOtherElement) {
  const Mesh mesh = sphereMesh(10, 12, 40.0f);
  SpiralOptions plain;
  plain.hops = 2;
  plain.length = 40;
  SpiralOptions dilated = plain;
  dilated.dilation = 2;
  dilated.length = 20;
  const SpiralSet a = buildSpirals(mesh, plain);
  const SpiralSet b = buildSpirals(mesh, dilated);
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    EXPECT_EQ(b.spiral(v)[0], a.spiral(v)[0]);
    for (int k = 1; k < 20; ++k) EXPECT_EQ(b.spiral(v)[k], a.spiral(v)[1 + 2 * (k - 1)]) << "vertex " << v << " slot " << k;
  }
}

TEST(SpiralOrdering, NonManifoldMultiComponentTemplate) {
  // A grid with a fin (a third triangle on one interior edge), a separate sphere, and an unreferenced vertex.
  Mesh mesh = gridMesh(5, 5);
  const int32_t finTip = static_cast<int32_t>(mesh.vertexCount());
  mesh.positions.insert(mesh.positions.end(), {2.5f, 2.5f, 1.5f});
  mesh.triangles.push_back({gridIndex(2, 2, 5), gridIndex(3, 3, 5), finTip});
  appendMesh(mesh, sphereMesh(6, 8, 1.0f, 10, 0, 0));
  const int32_t lonely = static_cast<int32_t>(mesh.vertexCount());
  mesh.positions.insert(mesh.positions.end(), {-5.0f, -5.0f, -5.0f});

  const SpiralSet set = spiralsWithLength(mesh, 2, 40);
  EXPECT_EQ(set.references.size(), 3u);
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    const std::set<int32_t> expected = oneRing(mesh, static_cast<int32_t>(v));
    std::set<int32_t> inSpiral(set.spiral(v) + 1, set.spiral(v) + set.length);
    for (int32_t w : expected) EXPECT_TRUE(inSpiral.count(w)) << "vertex " << v << " misses neighbour " << w;
    std::vector<int32_t> real;
    for (int k = 0; k < set.length; ++k) {
      if (set.spiral(v)[k] != set.paddingIndex()) real.push_back(set.spiral(v)[k]);
    }
    EXPECT_EQ(std::set<int32_t>(real.begin(), real.end()).size(), real.size()) << "vertex " << v << " repeats a vertex";
  }
  EXPECT_EQ(set.spiral(lonely)[0], lonely);
  for (int k = 1; k < set.length; ++k) EXPECT_EQ(set.spiral(lonely)[k], set.paddingIndex());
  // The fin's edge vertices see the fin tip in their first ring.
  std::vector<int32_t> edgeVertex(set.spiral(gridIndex(2, 2, 5)), set.spiral(gridIndex(2, 2, 5)) + 9);
  EXPECT_NE(std::find(edgeVertex.begin(), edgeVertex.end(), finTip), edgeVertex.end());
}

TEST(SpiralOrdering, ReferencesAreCheckedPerComponent) {
  Mesh mesh = gridMesh(4, 4);
  appendMesh(mesh, sphereMesh(5, 6, 1.0f, 10, 0, 0));
  EXPECT_THROW(spiralsWithLength(mesh, 1, 0, {0}), std::invalid_argument);         // second component missing
  EXPECT_THROW(spiralsWithLength(mesh, 1, 0, {0, 1}), std::invalid_argument);      // two in one component
  EXPECT_THROW(spiralsWithLength(mesh, 1, 0, {0, 100000}), std::invalid_argument); // out of range
  const SpiralSet set = spiralsWithLength(mesh, 1, 0, {20, 3});                     // any order is fine
  EXPECT_EQ(set.references, (std::vector<int32_t>{3, 20}));
  SpiralOptions bad;
  bad.hops = 0;
  EXPECT_THROW(buildSpirals(mesh, bad), std::invalid_argument);
}

TEST(SpiralOrdering, ChosenReferenceIsTheFrontmostVertexOfEachComponent) {
  Mesh mesh = sphereMesh(8, 10, 5.0f);
  appendMesh(mesh, sphereMesh(8, 10, 1.0f, 10, 0, 0));
  const SpiralSet set = spiralsWithLength(mesh, 1, 0);
  ASSERT_EQ(set.references.size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    const int32_t r = set.references[c];
    const size_t begin = c == 0 ? 0 : mesh.vertexCount() / 2, end = c == 0 ? mesh.vertexCount() / 2 : mesh.vertexCount();
    for (size_t v = begin; v < end; ++v) EXPECT_LE(mesh.positions[3 * v + 2], mesh.positions[3 * r + 2]);
  }
}

}  // namespace
}  // namespace n3dmm
