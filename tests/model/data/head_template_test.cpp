#include "model/data/head_template.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <utility>

#include "model/data/head_shape.h"
#include "model/geometry/rim_stitching.h"

namespace n3dmm {
namespace {

constexpr double kPi = 3.14159265358979323846;

const HeadTemplate& head() {
  static const HeadTemplate instance = buildHeadTemplate();
  return instance;
}

Vec3d at(const Mesh& mesh, int32_t v) {
  return {mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]};
}

Vec3d normalOf(const Mesh& mesh, const Triangle& t) {
  return cross(at(mesh, t[1]) - at(mesh, t[0]), at(mesh, t[2]) - at(mesh, t[0]));
}

Vec3d centroidOf(const Mesh& mesh, const Triangle& t) {
  return (at(mesh, t[0]) + at(mesh, t[1]) + at(mesh, t[2])) * (1.0 / 3);
}

double minimumAngleDegrees(const Mesh& mesh, const Triangle& t) {
  double smallest = 180;
  for (int k = 0; k < 3; ++k) {
    const Vec3d a = at(mesh, t[k]), b = at(mesh, t[(k + 1) % 3]), c = at(mesh, t[(k + 2) % 3]);
    const double cosine = dot(normalized(b - a), normalized(c - a));
    smallest = std::min(smallest, std::acos(std::max(-1.0, std::min(1.0, cosine))) * 180 / kPi);
  }
  return smallest;
}

// Neighbours of every vertex over the triangles.
std::vector<std::set<int32_t>> neighbours(const Mesh& mesh) {
  std::vector<std::set<int32_t>> ring(mesh.vertexCount());
  for (const Triangle& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      ring[t[k]].insert(t[(k + 1) % 3]);
      ring[t[k]].insert(t[(k + 2) % 3]);
    }
  }
  return ring;
}

TEST(HeadTemplate, CountsAndComponentsAreTheHeadSurfaceAndTwoEyeballs) {
  const HeadTemplate& h = head();
  const Mesh& mesh = h.mesh;
  std::printf("[ template ] %zu vertices (%zu skin, %zu cavity, %zu per eyeball), %zu triangles\n",
              mesh.vertexCount(), h.skinVertexCount, h.cavityVertexCount, h.eyeballVertexCount,
              mesh.triangleCount());
  EXPECT_GE(mesh.vertexCount(), 5000u);
  EXPECT_LE(mesh.vertexCount(), 6600u);
  const Components components = connectedComponents(mesh.vertexCount(), mesh.triangles);
  ASSERT_EQ(components.count, 3);
  ASSERT_EQ(h.surfaceVertexCount() + 2 * h.eyeballVertexCount, mesh.vertexCount());
  ASSERT_EQ(h.cavityFirstVertex, h.skinVertexCount);
  for (size_t v = 0; v < h.surfaceVertexCount(); ++v) ASSERT_EQ(components.labelOfVertex[v], 0) << v;
  for (int eye = 0; eye < 2; ++eye) {
    for (size_t i = 0; i < h.eyeballVertexCount; ++i) {
      const size_t v = h.eyeballFirstVertex[eye] + i;
      ASSERT_EQ(components.labelOfVertex[v], eye + 1) << v;
      const double r = length(at(mesh, static_cast<int32_t>(v)) - h.eyeCentres[eye]);
      ASSERT_GE(r, h.eyeballRadius - 1e-3);
      ASSERT_LE(r, h.eyeballRadius + h.corneaBulge + 1e-3);
    }
  }
  // A cornea: the front of each eyeball bulges.
  double apex = 0;
  for (size_t i = 0; i < h.eyeballVertexCount; ++i) {
    apex = std::max(apex, at(mesh, static_cast<int32_t>(h.eyeballFirstVertex[0] + i)).z - h.eyeCentres[0].z);
  }
  EXPECT_GT(apex, h.eyeballRadius + 0.5 * h.corneaBulge);
  EXPECT_GT(h.eyeCentres[0].x, 20);
  EXPECT_LT(h.eyeCentres[1].x, -20);
  EXPECT_GT(h.cavityVertexCount, 150u);
}

TEST(HeadTemplate, IsAnAdultHeadInMillimetresLookingAlongZ) {
  const HeadTemplate& h = head();
  const Mesh& mesh = h.mesh;
  const BoundingBox box = boundingBox(mesh.positions.data(), mesh.vertexCount());
  const double width = box.max[0] - box.min[0], height = box.max[1] - box.min[1],
               depth = box.max[2] - box.min[2];
  std::printf("[ template ] %.0f x %.0f x %.0f mm\n", width, height, depth);
  EXPECT_GE(width, 150);  // ear to ear
  EXPECT_LE(width, 200);
  EXPECT_GE(height, 240);  // top of the head to the bottom of the neck
  EXPECT_LE(height, 300);
  EXPECT_GE(depth, 190);  // nose tip to the back of the head
  EXPECT_LE(depth, 250);
  EXPECT_LT(std::abs(box.min[0] + box.max[0]), 1.0);
  const Vec3d nose = at(mesh, h.noseTipVertex);
  EXPECT_FLOAT_EQ(static_cast<float>(nose.z), box.max[2]);
  EXPECT_LT(std::abs(nose.x), 1.0);
  EXPECT_LT(nose.y, h.eyeCentres[0].y);
  EXPECT_GT(at(mesh, h.foreheadVertex).y, h.eyeCentres[0].y + 30);
  EXPECT_GT(at(mesh, h.vertexTopVertex).y, h.eyeCentres[0].y + 90);
  EXPECT_LT(at(mesh, h.chinVertex).y, h.mouthCentre.y - 20);
  // Ears stand out on both sides, level with the eyes and behind them.
  for (int side = 0; side < 2; ++side) {
    const Vec3d ear = at(mesh, h.earTipVertices[side]);
    EXPECT_GT(std::abs(ear.x), 80) << side;
    EXPECT_LT(ear.z, h.eyeCentres[0].z - 60) << side;
    EXPECT_GT(ear.x * (side == 0 ? 1 : -1), 0) << side;
  }
}

TEST(HeadTemplate, IsManifoldWithThreeRimsNeckAndEyes) {
  const HeadTemplate& h = head();
  const Mesh& mesh = h.mesh;
  std::map<std::pair<int32_t, int32_t>, int> directed;
  for (const Triangle& t : mesh.triangles) {
    ASSERT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [edge, count] : directed)
    ASSERT_EQ(count, 1) << "edge " << edge.first << "-" << edge.second;
  // boundaryLoops throws for a vertex on two boundary fans (a pinched, non-manifold vertex).
  const auto loops = boundaryLoops(mesh.vertexCount(), mesh.triangles);
  ASSERT_EQ(loops.size(), 3u) << "the neck and two eye openings; the lips are closed, not a hole";
  std::set<int32_t> onLoops;
  for (const auto& loop : loops) onLoops.insert(loop.begin(), loop.end());
  for (int32_t v : h.neckRim) {
    EXPECT_TRUE(onLoops.count(v));
    EXPECT_NEAR(at(mesh, v).y, HeadShape::neckBottomY(), 0.5);
  }
  for (int eye = 0; eye < 2; ++eye) {
    for (int32_t v : h.upperLidRims[eye]) EXPECT_TRUE(onLoops.count(v));
    for (int32_t v : h.lowerLidRims[eye]) EXPECT_TRUE(onLoops.count(v));
    EXPECT_EQ(h.upperLidRims[eye].front(), h.lowerLidRims[eye].front());
    EXPECT_EQ(h.upperLidRims[eye].back(), h.lowerLidRims[eye].back());
  }
  EXPECT_EQ(onLoops.size(), h.neckRim.size() + 2 * (h.upperLidRims[0].size() + h.lowerLidRims[0].size() - 2));
}

TEST(HeadTemplate, TrianglesFaceOutOfTheHeadIntoTheCavityAndOutOfTheEyeballs) {
  const HeadTemplate& h = head();
  const Mesh& mesh = h.mesh;
  size_t skin = 0, skinOut = 0, cavity = 0, cavityIn = 0;
  for (const Triangle& t : mesh.triangles) {
    const Vec3d n = normalOf(mesh, t), c = centroidOf(mesh, t);
    const int eye = h.eyeballOf(static_cast<size_t>(t[0]));
    if (eye >= 0) {
      ASSERT_GT(dot(n, c - h.eyeCentres[eye]), 0);
    } else if (h.isCavity(static_cast<size_t>(t[0])) || h.isCavity(static_cast<size_t>(t[1])) ||
               h.isCavity(static_cast<size_t>(t[2]))) {
      ++cavity;
      cavityIn += dot(n, h.cavityCentre - c) > 0;
    } else {
      ++skin;
      skinOut += dot(n, c - HeadShape::centre()) > 0;
    }
  }
  EXPECT_GT(skinOut, 0.99 * skin);
  EXPECT_GT(cavityIn, 0.95 * cavity);
  // The whole surface with its three rims capped by fans encloses a positive volume (outward orientation).
  double volume = 0;
  for (const Triangle& t : mesh.triangles) {
    if (h.eyeballOf(static_cast<size_t>(t[0])) >= 0) continue;
    volume += dot(at(mesh, t[0]), cross(at(mesh, t[1]), at(mesh, t[2]))) / 6;
  }
  for (const auto& loop : boundaryLoops(
           h.surfaceVertexCount(), std::vector<Triangle>(mesh.triangles.begin(), mesh.triangles.end()))) {
    Vec3d centre;
    for (int32_t v : loop) centre = centre + at(mesh, v) * (1.0 / loop.size());
    for (size_t k = 0; k < loop.size(); ++k) {
      // The cap runs against the loop's direction.
      volume += dot(centre, cross(at(mesh, loop[(k + 1) % loop.size()]), at(mesh, loop[k]))) / 6;
    }
  }
  std::printf("[ template ] enclosed volume %.2f litres\n", volume * 1e-6);
  EXPECT_GT(volume * 1e-6, 2.5);
  EXPECT_LT(volume * 1e-6, 7.0);
}

TEST(HeadTemplate, TrianglesAreWellShaped) {
  const Mesh& mesh = head().mesh;
  size_t below30 = 0;
  double smallest = 180, sum = 0;
  for (const Triangle& t : mesh.triangles) {
    const double angle = minimumAngleDegrees(mesh, t);
    below30 += angle < 30;
    smallest = std::min(smallest, angle);
    sum += angle;
  }
  const double share = static_cast<double>(below30) / mesh.triangleCount();
  std::printf("[ template ] minimum angle %.1f deg, mean minimum angle %.1f deg, %.2f%% below 30 deg\n",
              smallest, sum / mesh.triangleCount(), 100 * share);
  EXPECT_LT(share, 0.05);
  EXPECT_GT(smallest, 10.0);
}

TEST(HeadTemplate, EdgesAreFinerAtTheFeaturesThanOnTheScalpAndNeck) {
  const HeadTemplate& h = head();
  const Mesh& mesh = h.mesh;
  std::map<std::string, std::pair<double, int>> regions;
  auto regionOf = [&](Vec3d p) -> std::string {
    if (length(p - h.eyeCentres[0]) < 18 || length(p - h.eyeCentres[1]) < 18) return "eyes";
    if (length(p - h.mouthCentre) < 14) return "lips";
    if (p.z > 60 && std::abs(p.x) < 12 && p.y > -30 && p.y < 15) return "nose";
    if (std::abs(p.x) > 75 && std::abs(p.y - 2) < 25 && std::abs(p.z + 20) < 18) return "ears";
    if (p.z < -40 || p.y > 90 || p.y < -120) return "scalp, back and neck";
    return "";
  };
  for (size_t t = 0; t < h.skinVertexCount; ++t) (void)t;
  for (const Triangle& t : mesh.triangles) {
    if (h.eyeballOf(static_cast<size_t>(t[0])) >= 0 || h.isCavity(static_cast<size_t>(t[0]))) continue;
    for (int k = 0; k < 3; ++k) {
      const Vec3d a = at(mesh, t[k]), b = at(mesh, t[(k + 1) % 3]);
      const std::string region = regionOf((a + b) * 0.5);
      if (region.empty()) continue;
      regions[region].first += length(b - a);
      regions[region].second += 1;
    }
  }
  std::map<std::string, double> mean;
  for (const auto& [name, sum] : regions) {
    mean[name] = sum.first / sum.second;
    std::printf("[ template ] mean edge %-22s %.2f mm\n", name.c_str(), mean[name]);
  }
  const double coarse = mean.at("scalp, back and neck");
  EXPECT_GT(coarse, 6.0);
  for (const char* fine : {"eyes", "lips"}) EXPECT_LT(mean.at(fine), 0.4 * coarse) << fine;
  for (const char* fine : {"nose", "ears"}) EXPECT_LT(mean.at(fine), 0.6 * coarse) << fine;
}

// A regular lattice shows as rows of aligned edges: chains of edges that run on straight through vertex
// after vertex, across the whole surface (nearly every edge is in a long run). A remeshed surface has
// valences near six; between its scattered valence 5 and 7 vertices short hexagonal patches remain, but
// few runs reach four edges and none crosses a feature.
TEST(HeadTemplate, HasNoGridArtefacts) {
  const HeadTemplate& h = head();
  const Mesh& mesh = h.mesh;
  const auto ring = neighbours(mesh);
  std::set<int32_t> rims;
  for (const auto& loop : boundaryLoops(mesh.vertexCount(), mesh.triangles))
    rims.insert(loop.begin(), loop.end());
  size_t interior = 0, regular = 0;
  for (size_t v = 0; v < h.surfaceVertexCount(); ++v) {
    if (rims.count(static_cast<int32_t>(v))) continue;
    ++interior;
    regular += ring[v].size() >= 5 && ring[v].size() <= 7;
  }
  // Edges joined where one continues another within 5 degrees; chains are the joined groups. The rims and
  // lip lines are curves by design and do not count.
  std::set<int32_t> lines = rims;
  lines.insert(h.upperLipLine.begin(), h.upperLipLine.end());
  lines.insert(h.lowerLipLine.begin(), h.lowerLipLine.end());
  std::map<std::pair<int32_t, int32_t>, int32_t> edgeIndex;
  for (size_t v = 0; v < h.surfaceVertexCount(); ++v) {
    for (int32_t w : ring[v])
      edgeIndex.emplace(std::minmax(static_cast<int32_t>(v), w), static_cast<int32_t>(edgeIndex.size()));
  }
  std::vector<int32_t> parent(edgeIndex.size());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int32_t>(i);
  std::function<int32_t(int32_t)> root = [&](int32_t i) {
    return parent[i] == i ? i : parent[i] = root(parent[i]);
  };
  for (size_t v = 0; v < h.surfaceVertexCount(); ++v) {
    const Vec3d p = at(mesh, static_cast<int32_t>(v));
    if (lines.count(static_cast<int32_t>(v))) continue;
    for (int32_t a : ring[v]) {
      for (int32_t b : ring[v]) {
        if (a < b &&
            dot(normalized(at(mesh, a) - p), normalized(at(mesh, b) - p)) < std::cos(175 * kPi / 180)) {
          parent[root(edgeIndex.at(std::minmax(static_cast<int32_t>(v), a)))] =
              root(edgeIndex.at(std::minmax(static_cast<int32_t>(v), b)));
        }
      }
    }
  }
  std::map<int32_t, size_t> chainLength;
  for (size_t i = 0; i < parent.size(); ++i) ++chainLength[root(static_cast<int32_t>(i))];
  size_t inLongChains = 0, longest = 0;
  for (const auto& [chain, edges] : chainLength) {
    if (edges >= 4) inLongChains += edges;
    longest = std::max(longest, edges);
  }
  const double share = static_cast<double>(inLongChains) / parent.size();
  std::printf(
      "[ template ] valence 5-7: %.1f%%; edges in straight runs of 4 or more: %.2f%%, longest run %zu\n",
      100.0 * regular / interior, 100 * share, longest);
  EXPECT_GT(static_cast<double>(regular) / interior, 0.95);
  EXPECT_LT(share, 0.10);
  EXPECT_LT(longest, 20u);
}

TEST(HeadTemplate, LipsMeetAlongTheLipLineAtRest) {
  const HeadTemplate& h = head();
  const Mesh& mesh = h.mesh;
  ASSERT_EQ(h.upperLipLine.size(), h.lowerLipLine.size());
  ASSERT_GE(h.upperLipLine.size(), 16u);
  EXPECT_EQ(h.upperLipLine.front(), h.lowerLipLine.front());
  EXPECT_EQ(h.upperLipLine.back(), h.lowerLipLine.back());
  for (size_t k = 1; k + 1 < h.upperLipLine.size(); ++k) {
    EXPECT_NE(h.upperLipLine[k], h.lowerLipLine[k]);
    EXPECT_LT(length(at(mesh, h.upperLipLine[k]) - at(mesh, h.lowerLipLine[k])), 1e-4) << k;
    EXPECT_GT(at(mesh, h.upperLipLine[k]).x, at(mesh, h.upperLipLine[k - 1]).x);
  }
  EXPECT_NEAR(at(mesh, h.upperLipLine.front()).x, -HeadShape::mouthHalfWidth(), 0.01);
  // Each lip line vertex joins the skin to the cavity: both kinds of triangle use it.
  for (int32_t v : h.upperLipLine) {
    bool skin = false, cavity = false;
    for (const Triangle& t : mesh.triangles) {
      if (t[0] != v && t[1] != v && t[2] != v) continue;
      const bool anyCavity = h.isCavity(static_cast<size_t>(t[0])) || h.isCavity(static_cast<size_t>(t[1])) ||
                             h.isCavity(static_cast<size_t>(t[2]));
      (anyCavity ? cavity : skin) = true;
    }
    EXPECT_TRUE(skin && cavity) << v;
  }
}

TEST(HeadTemplate, IsDeterministic) {
  const HeadTemplate again = buildHeadTemplate();
  EXPECT_EQ(again.mesh.positions, head().mesh.positions);
  EXPECT_EQ(again.mesh.triangles, head().mesh.triangles);
  EXPECT_EQ(again.upperLipLine, head().upperLipLine);
}

}  // namespace
}  // namespace n3dmm
