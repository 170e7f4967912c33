#include "model/geometry/closest_triangle.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/core/random.h"

namespace n3dmm {
namespace {

using Point = std::array<float, 3>;

Point vertexOf(const std::vector<float>& positions, int32_t v) {
  return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
}

Point randomPoint(Random& rng, double low, double high) {
  return {static_cast<float>(rng.uniform(low, high)), static_cast<float>(rng.uniform(low, high)),
          static_cast<float>(rng.uniform(low, high))};
}

// The reference the tree must reproduce exactly: every triangle, smallest distance, then lowest index.
ClosestPoint bruteForce(const std::vector<float>& positions, const std::vector<Triangle>& triangles,
                        const Point& point) {
  ClosestPoint best;
  for (size_t t = 0; t < triangles.size(); ++t) {
    ClosestPoint candidate =
        closestPointOnTriangle(point, vertexOf(positions, triangles[t][0]),
                               vertexOf(positions, triangles[t][1]), vertexOf(positions, triangles[t][2]));
    if (best.triangle < 0 || candidate.squaredDistance < best.squaredDistance) {
      best = candidate;
      best.triangle = static_cast<int32_t>(t);
    }
  }
  return best;
}

void expectValidWeights(const ClosestPoint& result) {
  float sum = 0;
  for (float weight : result.barycentric) {
    EXPECT_TRUE(std::isfinite(weight));
    EXPECT_GE(weight, 0.0f);
    sum += weight;
  }
  EXPECT_NEAR(sum, 1.0f, 1e-6f);
  EXPECT_TRUE(std::isfinite(result.squaredDistance));
  EXPECT_GE(result.squaredDistance, 0.0f);
}

void expectSameResult(const ClosestPoint& actual, const ClosestPoint& expected, const std::string& where) {
  EXPECT_EQ(actual.triangle, expected.triangle) << where;
  EXPECT_EQ(actual.squaredDistance, expected.squaredDistance) << where;
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(actual.barycentric[k], expected.barycentric[k]) << where << " corner " << k;
}

struct Soup {
  std::vector<float> positions;
  std::vector<Triangle> triangles;
};

// Independent triangles of mixed sizes around `offset`; every 13th is collapsed to a segment or a point and
// every 11th repeats an earlier triangle, so degenerate cases and exact ties are part of the comparison.
Soup randomSoup(Random& rng, size_t count, double offset) {
  Soup soup;
  for (size_t t = 0; t < count; ++t) {
    int32_t base = static_cast<int32_t>(soup.positions.size() / 3);
    if (t % 11 == 10) {
      soup.triangles.push_back(soup.triangles[rng.below(soup.triangles.size())]);
      continue;
    }
    double size = std::exp(rng.uniform(std::log(0.005), std::log(0.6)));
    Point centre = randomPoint(rng, offset - 1, offset + 1);
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c)
        soup.positions.push_back(static_cast<float>(centre[c] + size * rng.normal()));
    }
    if (t % 13 == 5) {
      for (int c = 0; c < 3; ++c) soup.positions[3 * (base + 2) + c] = soup.positions[3 * base + c];
    } else if (t % 13 == 9) {
      for (int c = 0; c < 3; ++c) {
        float value = soup.positions[3 * base + c];
        soup.positions[3 * (base + 1) + c] = soup.positions[3 * (base + 2) + c] = value;
      }
    }
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  return soup;
}

TEST(ClosestTriangleTreeTest, MatchesBruteForceOnRandomSoups) {
  Random rng(20190101);
  int checked = 0;
  for (double offset : {0.0, 1000.0}) {
    for (size_t count : {1u, 2u, 7u, 60u, 800u}) {
      Soup soup = randomSoup(rng, count, offset);
      ClosestTriangleTree tree(soup.positions.data(), soup.positions.size() / 3, soup.triangles);
      ASSERT_EQ(tree.triangleCount(), soup.triangles.size());
      for (int q = 0; q < 300; ++q) {
        // Mostly near the soup, some far outside it, some exactly on a corner (distance-0 ties).
        Point point = q % 10 == 0   ? randomPoint(rng, offset - 30, offset + 30)
                      : q % 10 == 1 ? vertexOf(soup.positions, soup.triangles[rng.below(count)][rng.below(3)])
                                    : randomPoint(rng, offset - 1.3, offset + 1.3);
        ClosestPoint expected = bruteForce(soup.positions, soup.triangles, point);
        ClosestPoint actual = tree.closest(point);
        expectSameResult(actual, expected,
                         "soup of " + std::to_string(count) + " at " + std::to_string(offset) + ", query " +
                             std::to_string(q));
        expectValidWeights(actual);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 3000);
}

TEST(ClosestTriangleTest, PointOnTriangleGivesZeroDistanceAndItsWeights) {
  Random rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    Point a = randomPoint(rng, -1, 1), b = randomPoint(rng, -1, 1), c = randomPoint(rng, -1, 1);
    double u = rng.uniform(), v = rng.uniform() * (1 - u);
    double w = 1 - u - v;
    Point point;
    for (int k = 0; k < 3; ++k) point[k] = static_cast<float>(u * a[k] + v * b[k] + w * c[k]);
    ClosestPoint result = closestPointOnTriangle(point, a, b, c);
    // The query itself is rounded to float, so "on the triangle" holds to float precision.
    EXPECT_LT(result.squaredDistance, 1e-12f) << "trial " << trial;
    // Weights are ill-conditioned on slivers; the random triangles here are rarely that thin, so the
    // tolerance is scaled by how well-shaped each one is.
    double ab[3], ac[3];
    for (int k = 0; k < 3; ++k) {
      ab[k] = b[k] - a[k];
      ac[k] = c[k] - a[k];
    }
    double cross2 = std::pow(ab[1] * ac[2] - ab[2] * ac[1], 2) + std::pow(ab[2] * ac[0] - ab[0] * ac[2], 2) +
                    std::pow(ab[0] * ac[1] - ab[1] * ac[0], 2);
    if (cross2 < 1e-2) continue;
    EXPECT_NEAR(result.barycentric[0], u, 1e-5) << "trial " << trial;
    EXPECT_NEAR(result.barycentric[1], v, 1e-5) << "trial " << trial;
    EXPECT_NEAR(result.barycentric[2], w, 1e-5) << "trial " << trial;
  }
  // The same through the tree on a triangle whose plane is exactly representable: distance exactly 0.
  std::vector<float> positions = {0, 0, 0, 2, 0, 0, 0, 4, 0};
  ClosestTriangleTree tree(positions.data(), 3, {{0, 1, 2}});
  ClosestPoint result = tree.closest({0.5f, 1.0f, 0.0f});
  EXPECT_EQ(result.triangle, 0);
  EXPECT_EQ(result.squaredDistance, 0.0f);
  EXPECT_NEAR(result.barycentric[0], 0.5f, 1e-6f);
  EXPECT_NEAR(result.barycentric[1], 0.25f, 1e-6f);
  EXPECT_NEAR(result.barycentric[2], 0.25f, 1e-6f);
}

TEST(ClosestTriangleTest, VertexQueryGivesOneHotWeight) {
  Random rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    std::array<Point, 3> corners = {randomPoint(rng, -1, 1), randomPoint(rng, -1, 1),
                                    randomPoint(rng, -1, 1)};
    for (int corner = 0; corner < 3; ++corner) {
      // Against both unit edge directions leaving the corner, plus a random lift: inside the corner's
      // Voronoi region even for obtuse triangles.
      const Point& apex = corners[corner];
      const Point& next = corners[(corner + 1) % 3];
      const Point& previous = corners[(corner + 2) % 3];
      double toNext = 0, toPrevious = 0;
      for (int k = 0; k < 3; ++k) {
        toNext += (next[k] - apex[k]) * (next[k] - apex[k]);
        toPrevious += (previous[k] - apex[k]) * (previous[k] - apex[k]);
      }
      double length = rng.uniform(0.01, 1);
      Point lift = randomPoint(rng, -0.3, 0.3);
      Point beyond;
      for (int k = 0; k < 3; ++k) {
        double outward =
            (next[k] - apex[k]) / std::sqrt(toNext) + (previous[k] - apex[k]) / std::sqrt(toPrevious);
        beyond[k] = static_cast<float>(apex[k] - length * outward);
      }
      // The lift is kept only if it stays in the region (it is tested, not assumed).
      Point lifted = {beyond[0] + lift[0], beyond[1] + lift[1], beyond[2] + lift[2]};
      double alongNext = 0, alongPrevious = 0;
      for (int k = 0; k < 3; ++k) {
        alongNext += (lifted[k] - apex[k]) * (next[k] - apex[k]);
        alongPrevious += (lifted[k] - apex[k]) * (previous[k] - apex[k]);
      }
      if (alongNext < 0 && alongPrevious < 0) beyond = lifted;
      for (const Point& query : {apex, beyond}) {
        ClosestPoint result = closestPointOnTriangle(query, corners[0], corners[1], corners[2]);
        for (int k = 0; k < 3; ++k) {
          EXPECT_EQ(result.barycentric[k], k == corner ? 1.0f : 0.0f)
              << "trial " << trial << " corner " << corner;
        }
        double expected = 0;
        for (int k = 0; k < 3; ++k) expected += (query[k] - apex[k]) * (query[k] - apex[k]);
        EXPECT_NEAR(result.squaredDistance, expected, 1e-6 * expected);
      }
      EXPECT_EQ(closestPointOnTriangle(apex, corners[0], corners[1], corners[2]).squaredDistance, 0.0f);
    }
  }
}

TEST(ClosestTriangleTest, PointsOffAnEdgeWeightOnlyTheEdgeCorners) {
  // Right triangle in z = 0 with edges along the axes and the hypotenuse x + y = 1.
  const Point a = {0, 0, 0}, b = {1, 0, 0}, c = {0, 1, 0};
  Random rng(13);
  for (int trial = 0; trial < 300; ++trial) {
    float t = static_cast<float>(rng.uniform(0.02, 0.98));
    float away = static_cast<float>(rng.uniform(0.01, 0.5));
    float lift = static_cast<float>(rng.uniform(-0.5, 0.5));
    // Edge ab (y < 0): weights (1 - t, t, 0).
    ClosestPoint ab = closestPointOnTriangle({t, -away, lift}, a, b, c);
    EXPECT_EQ(ab.barycentric[2], 0.0f);
    EXPECT_NEAR(ab.barycentric[1], t, 1e-6f);
    EXPECT_NEAR(ab.squaredDistance, away * away + lift * lift, 1e-6f);
    // Edge ca (x < 0): weights (1 - t, 0, t).
    ClosestPoint ca = closestPointOnTriangle({-away, t, lift}, a, b, c);
    EXPECT_EQ(ca.barycentric[1], 0.0f);
    EXPECT_NEAR(ca.barycentric[2], t, 1e-6f);
    EXPECT_NEAR(ca.squaredDistance, away * away + lift * lift, 1e-6f);
    // Edge bc, out along its normal (1, 1) / sqrt(2): weights (0, 1 - t, t).
    float step = away / std::sqrt(2.0f);
    ClosestPoint bc = closestPointOnTriangle({1 - t + step, t + step, lift}, a, b, c);
    EXPECT_EQ(bc.barycentric[0], 0.0f);
    EXPECT_NEAR(bc.barycentric[2], t, 1e-6f);
    EXPECT_NEAR(bc.squaredDistance, away * away + lift * lift, 1e-6f);
  }
}

// Squared distance to segment xy in double, written independently of the library.
double segmentDistance2(const Point& p, const Point& x, const Point& y) {
  double d[3], e[3], dd = 0, de = 0;
  for (int k = 0; k < 3; ++k) {
    d[k] = static_cast<double>(y[k]) - x[k];
    e[k] = static_cast<double>(p[k]) - x[k];
    dd += d[k] * d[k];
    de += d[k] * e[k];
  }
  double t = dd > 0 ? std::fmin(std::fmax(de / dd, 0.0), 1.0) : 0.0;
  double sum = 0;
  for (int k = 0; k < 3; ++k) sum += (e[k] - t * d[k]) * (e[k] - t * d[k]);
  return sum;
}

TEST(ClosestTriangleTest, DegenerateTrianglesGiveFiniteResults) {
  Random rng(17);
  const Point o = {0.25f, -0.5f, 1.0f};
  const std::vector<std::array<Point, 3>> degenerate = {
      {o, o, o},                                                        // a point
      {o, o, Point{1.25f, 0.5f, 2.0f}},                                 // two corners coincide
      {Point{1.25f, 0.5f, 2.0f}, o, o},                                 // the other two coincide
      {o, Point{1.25f, 0.5f, 2.0f}, Point{0.75f, 0.0f, 1.5f}},          // collinear, third corner inside
      {Point{0.75f, 0.0f, 1.5f}, o, Point{1.25f, 0.5f, 2.0f}},          // collinear, first corner inside
      {o, Point{1.25f, 0.5f, 2.0f}, Point{2.25f, 1.5f, 3.0f + 1e-7f}},  // collinear up to float rounding
  };
  for (size_t d = 0; d < degenerate.size(); ++d) {
    const auto& [a, b, c] = degenerate[d];
    for (int trial = 0; trial < 200; ++trial) {
      Point query = trial == 0 ? a : randomPoint(rng, -3, 3);
      ClosestPoint result = closestPointOnTriangle(query, a, b, c);
      expectValidWeights(result);
      double expected = std::fmin(std::fmin(segmentDistance2(query, a, b), segmentDistance2(query, b, c)),
                                  segmentDistance2(query, c, a));
      EXPECT_NEAR(result.squaredDistance, expected, 1e-5 * (1 + expected))
          << "triangle " << d << " trial " << trial;
    }
  }
  // A tree made only of degenerate triangles still answers like the brute force.
  std::vector<float> positions;
  std::vector<Triangle> triangles;
  for (const auto& corners : degenerate) {
    int32_t base = static_cast<int32_t>(positions.size() / 3);
    for (const Point& corner : corners) positions.insert(positions.end(), corner.begin(), corner.end());
    triangles.push_back({base, base + 1, base + 2});
  }
  ClosestTriangleTree tree(positions.data(), positions.size() / 3, triangles);
  for (int trial = 0; trial < 200; ++trial) {
    Point query = randomPoint(rng, -3, 3);
    expectSameResult(tree.closest(query), bruteForce(positions, triangles, query),
                     "query " + std::to_string(trial));
  }
}

// Reference written without Ericson's regions: the projection onto the plane when it falls inside,
// otherwise the nearest edge.
double referenceDistance2(const Point& p, const Point& a, const Point& b, const Point& c) {
  double ab[3], ac[3], ap[3];
  for (int k = 0; k < 3; ++k) {
    ab[k] = static_cast<double>(b[k]) - a[k];
    ac[k] = static_cast<double>(c[k]) - a[k];
    ap[k] = static_cast<double>(p[k]) - a[k];
  }
  auto dot = [](const double* x, const double* y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  // Solve for the in-plane coordinates (v, w) of the projection: Gram matrix times (v, w) = (ab.ap, ac.ap).
  double g11 = dot(ab, ab), g12 = dot(ab, ac), g22 = dot(ac, ac);
  double r1 = dot(ab, ap), r2 = dot(ac, ap);
  double determinant = g11 * g22 - g12 * g12;
  double v = (r1 * g22 - r2 * g12) / determinant;
  double w = (r2 * g11 - r1 * g12) / determinant;
  if (v >= 0 && w >= 0 && v + w <= 1) {
    double sum = 0;
    for (int k = 0; k < 3; ++k) sum += std::pow(ap[k] - v * ab[k] - w * ac[k], 2);
    return sum;
  }
  return std::fmin(std::fmin(segmentDistance2(p, a, b), segmentDistance2(p, b, c)),
                   segmentDistance2(p, c, a));
}

TEST(ClosestTriangleTest, MatchesAnIndependentReferenceOnRandomTriangles) {
  Random rng(37);
  for (int trial = 0; trial < 3000; ++trial) {
    Point a = randomPoint(rng, -1, 1), b = randomPoint(rng, -1, 1), c = randomPoint(rng, -1, 1);
    Point query = randomPoint(rng, -2, 2);
    ClosestPoint result = closestPointOnTriangle(query, a, b, c);
    expectValidWeights(result);
    double expected = referenceDistance2(query, a, b, c);
    EXPECT_NEAR(result.squaredDistance, expected, 1e-6 * expected + 1e-12) << "trial " << trial;
    // The weights must describe a point at that distance, not merely report it.
    double fromWeights = 0;
    for (int k = 0; k < 3; ++k) {
      double q = result.barycentric[0] * a[k] + result.barycentric[1] * b[k] + result.barycentric[2] * c[k];
      fromWeights += (query[k] - q) * (query[k] - q);
    }
    EXPECT_NEAR(fromWeights, expected, 1e-5 * expected + 1e-10) << "trial " << trial;
  }
}

TEST(ClosestTriangleTreeTest, TiesGoToTheLowestIndex) {
  // A fan of 24 triangles around the origin in z = 0, listed in a shuffled order: a query straight above
  // the centre is equally far from all of them.
  const int fan = 24;
  std::vector<float> positions = {0, 0, 0};
  for (int i = 0; i < fan; ++i) {
    double angle = 2 * 3.14159265358979323846 * i / fan;
    positions.insert(positions.end(),
                     {static_cast<float>(std::cos(angle)), static_cast<float>(std::sin(angle)), 0});
  }
  std::vector<Triangle> triangles;
  for (int i = 0; i < fan; ++i) triangles.push_back({0, 1 + i, 1 + (i + 1) % fan});
  Random rng(19);
  rng.shuffle(triangles);
  // Duplicates of every triangle appended in reverse: each query ties a triangle with its copy too.
  for (int i = fan - 1; i >= 0; --i) triangles.push_back(triangles[i]);
  ClosestTriangleTree tree(positions.data(), positions.size() / 3, triangles);

  for (float height : {0.0f, 0.25f, -3.0f}) {
    ClosestPoint centre = tree.closest({0, 0, height});
    EXPECT_EQ(centre.triangle, 0);
    EXPECT_EQ(centre.squaredDistance, height * height);
    EXPECT_EQ(centre.barycentric[0], 1.0f);
  }
  for (int trial = 0; trial < 300; ++trial) {
    Point query = randomPoint(rng, -1.5, 1.5);
    ClosestPoint result = tree.closest(query);
    EXPECT_LT(result.triangle, fan) << "a copy won over its original for query " << trial;
    expectSameResult(result, bruteForce(positions, triangles, query), "query " + std::to_string(trial));
  }

  // Two mirror-image triangles, equally far from the plane between them, in both orders.
  std::vector<float> mirrored = {0, 0, 1, 1, 0, 1, 0, 1, 1, 0, 0, -1, 1, 0, -1, 0, 1, -1};
  for (const std::vector<Triangle>& order :
       {std::vector<Triangle>{{0, 1, 2}, {3, 4, 5}}, std::vector<Triangle>{{3, 4, 5}, {0, 1, 2}}}) {
    ClosestTriangleTree pair(mirrored.data(), 6, order);
    ClosestPoint result = pair.closest({0.25f, 0.25f, 0});
    EXPECT_EQ(result.triangle, 0);
    EXPECT_EQ(result.squaredDistance, 1.0f);
  }
}

TEST(ClosestTriangleTreeTest, DeterministicAcrossTwoBuilds) {
  Random rng(23);
  Soup soup = randomSoup(rng, 2000, 0);
  ClosestTriangleTree first(soup.positions.data(), soup.positions.size() / 3, soup.triangles);
  ClosestTriangleTree second(soup.positions.data(), soup.positions.size() / 3, soup.triangles);
  for (int q = 0; q < 2000; ++q) {
    Point query = randomPoint(rng, -1.5, 1.5);
    expectSameResult(first.closest(query), second.closest(query), "query " + std::to_string(q));
  }
}

TEST(ClosestTriangleTreeTest, OnlyTheListedTrianglesTakePart) {
  Random rng(29);
  Soup soup = randomSoup(rng, 400, 0);
  // Every other triangle; the positions keep all vertices, including the unlisted triangles' ones.
  std::vector<Triangle> subset;
  for (size_t t = 0; t < soup.triangles.size(); t += 2) subset.push_back(soup.triangles[t]);
  ClosestTriangleTree tree(soup.positions.data(), soup.positions.size() / 3, subset);
  EXPECT_EQ(tree.triangleCount(), subset.size());
  int closerUnlisted = 0;
  for (int q = 0; q < 300; ++q) {
    Point query = randomPoint(rng, -1.2, 1.2);
    ClosestPoint result = tree.closest(query);
    expectSameResult(result, bruteForce(soup.positions, subset, query), "query " + std::to_string(q));
    if (bruteForce(soup.positions, soup.triangles, query).squaredDistance < result.squaredDistance)
      ++closerUnlisted;
  }
  // The unlisted half is often nearer: had it taken part, the results would differ.
  EXPECT_GT(closerUnlisted, 50);
}

TEST(ClosestTriangleTreeTest, RejectsBadInput) {
  std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  try {
    ClosestTriangleTree tree(positions.data(), 3, {{0, 1, 2}, {0, 3, 1}});
    FAIL() << "out-of-range index accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("triangle 1 corner 1: expected a vertex index in [0, 3), got 3"),
              std::string::npos)
        << error.what();
  }
  EXPECT_THROW(ClosestTriangleTree(positions.data(), 3, {{0, -1, 2}}), std::runtime_error);
  EXPECT_THROW(ClosestTriangleTree(nullptr, 3, {{0, 1, 2}}), std::runtime_error);
  positions[4] = std::nanf("");
  try {
    ClosestTriangleTree tree(positions.data(), 3, {{0, 1, 2}});
    FAIL() << "NaN corner accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("vertex 1 (triangle 0 corner 1): expected finite coordinates"),
              std::string::npos)
        << error.what();
  }
  positions[4] = 0;

  ClosestTriangleTree empty(positions.data(), 3, {});
  EXPECT_EQ(empty.triangleCount(), 0u);
  EXPECT_THROW(empty.closest({0, 0, 0}), std::logic_error);
  ClosestTriangleTree tree(positions.data(), 3, {{0, 1, 2}});
  EXPECT_THROW(tree.closest({0, std::nanf(""), 0}), std::runtime_error);
  EXPECT_THROW(tree.closest({INFINITY, 0, 0}), std::runtime_error);
}

// A wobbly torus sampled on a grid: stands in for a coarse mesh level, and a finer grid of the same
// surface for the vertices the up-sampling places on it.
std::array<float, 3> torusPoint(double s, double t) {
  double u = 2 * 3.14159265358979323846 * s, v = 2 * 3.14159265358979323846 * t;
  double minor = 0.35 + 0.05 * std::sin(3 * u) * std::cos(2 * v);
  return {static_cast<float>((1 + minor * std::cos(v)) * std::cos(u)),
          static_cast<float>((1 + minor * std::cos(v)) * std::sin(u)),
          static_cast<float>(minor * std::sin(v))};
}

Soup torus(int around, int section) {
  Soup mesh;
  for (int i = 0; i < around; ++i) {
    for (int j = 0; j < section; ++j) {
      Point p = torusPoint(static_cast<double>(i) / around, static_cast<double>(j) / section);
      mesh.positions.insert(mesh.positions.end(), p.begin(), p.end());
    }
  }
  auto index = [&](int i, int j) { return static_cast<int32_t>((i % around) * section + j % section); };
  for (int i = 0; i < around; ++i) {
    for (int j = 0; j < section; ++j) {
      mesh.triangles.push_back({index(i, j), index(i + 1, j), index(i + 1, j + 1)});
      mesh.triangles.push_back({index(i, j), index(i + 1, j + 1), index(i, j + 1)});
    }
  }
  return mesh;
}

// Prints timings rather than asserting them: the machine is shared, so only the best of a few passes is
// meaningful. The results of every pass must agree, and a sample of them with the brute force.
TEST(ClosestTriangleTreeTest, UpsamplingQueriesAreFast) {
  struct Case {
    int coarseAround, coarseSection, fineAround, fineSection;
  };
  using Clock = std::chrono::steady_clock;
  auto milliseconds = [](Clock::duration duration) {
    return std::chrono::duration<double, std::milli>(duration).count();
  };
  Random rng(31);
  double totalMs = 0;
  for (const Case& scale : {Case{70, 50, 200, 140}, Case{26, 25, 100, 50}}) {
    Soup coarse = torus(scale.coarseAround, scale.coarseSection);
    std::vector<Point> queries;
    for (int i = 0; i < scale.fineAround; ++i) {
      for (int j = 0; j < scale.fineSection; ++j) {
        Point p = torusPoint((i + 0.3) / scale.fineAround, (j + 0.6) / scale.fineSection);
        for (float& coordinate : p) coordinate += static_cast<float>(0.002 * rng.normal());
        queries.push_back(p);
      }
    }
    double bestBuildMs = INFINITY, bestQueryMs = INFINITY, worstQueryMs = 0;
    std::vector<ClosestPoint> firstPass;
    for (int pass = 0; pass < 3; ++pass) {
      auto start = Clock::now();
      ClosestTriangleTree tree(coarse.positions.data(), coarse.positions.size() / 3, coarse.triangles);
      auto built = Clock::now();
      std::vector<ClosestPoint> results;
      results.reserve(queries.size());
      for (const Point& query : queries) results.push_back(tree.closest(query));
      auto done = Clock::now();
      bestBuildMs = std::fmin(bestBuildMs, milliseconds(built - start));
      bestQueryMs = std::fmin(bestQueryMs, milliseconds(done - built));
      worstQueryMs = std::fmax(worstQueryMs, milliseconds(done - built));
      if (pass == 0) {
        firstPass = results;
        continue;
      }
      for (size_t q = 0; q < queries.size(); q += 101) {
        expectSameResult(results[q], firstPass[q],
                         "pass " + std::to_string(pass) + " query " + std::to_string(q));
      }
    }
    totalMs += bestBuildMs + bestQueryMs;
    std::printf(
        "[ closest  ] %zu queries vs %zu triangles, best of 3: build %.2f ms, queries %.2f ms "
        "(%.2f us each; slowest pass %.2f ms)\n",
        queries.size(), coarse.triangles.size(), bestBuildMs, bestQueryMs,
        1000 * bestQueryMs / queries.size(), worstQueryMs);
    for (size_t q = 0; q < queries.size(); q += 37) {
      expectSameResult(firstPass[q], bruteForce(coarse.positions, coarse.triangles, queries[q]),
                       "query " + std::to_string(q));
    }
  }
  std::printf("[ closest  ] both cases, build + queries: %.2f ms\n", totalMs);
}

}  // namespace
}  // namespace n3dmm
