#include "model/geometry/rim_stitching.h"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

namespace n3dmm {
namespace {

// Twice the signed area of a loop projected onto the plane across `outward`: negative when the loop runs
// clockwise seen from outside.
double signedArea(const std::vector<Vec3d>& points, Vec3d outward) {
  double area = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    area += dot(cross(points[i], points[(i + 1) % points.size()]), outward);
  }
  return area;
}

std::vector<double> arcLengthFractions(const std::vector<Vec3d>& loop) {
  std::vector<double> s(loop.size() + 1, 0.0);
  for (size_t i = 0; i < loop.size(); ++i) s[i + 1] = s[i] + length(loop[(i + 1) % loop.size()] - loop[i]);
  for (double& value : s) value /= s.back();
  return s;
}

// Removes triangles that would leave the boundary pinched or a triangle hanging by its corners: those with
// all three vertices on the boundary next to the cut, and those at a vertex on two boundary fans.
void removeHangingTriangles(std::vector<Triangle>& triangles, const std::set<int32_t>& cutVertices) {
  for (bool changed = true; changed;) {
    changed = false;
    std::map<std::pair<int32_t, int32_t>, int> directed;
    for (const Triangle& t : triangles) {
      for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
    }
    std::map<int32_t, int> boundaryOut;
    std::set<int32_t> onBoundary;
    for (const auto& [edge, count] : directed) {
      if (directed.count({edge.second, edge.first})) continue;
      ++boundaryOut[edge.first];
      onBoundary.insert(edge.first);
      onBoundary.insert(edge.second);
    }
    std::vector<Triangle> kept;
    for (const Triangle& t : triangles) {
      bool pinched = false, allOnBoundary = true, touchesCut = false;
      for (int32_t v : t) {
        const auto found = boundaryOut.find(v);
        pinched = pinched || (found != boundaryOut.end() && found->second > 1);
        allOnBoundary = allOnBoundary && onBoundary.count(v);
        touchesCut = touchesCut || cutVertices.count(v);
      }
      if (touchesCut && (pinched || allOnBoundary)) {
        changed = true;
      } else {
        kept.push_back(t);
      }
    }
    triangles.swap(kept);
  }
}

}  // namespace

std::vector<std::vector<int32_t>> boundaryLoops(size_t vertexCount, const std::vector<Triangle>& triangles) {
  std::map<std::pair<int32_t, int32_t>, int> directed;
  for (const Triangle& t : triangles) {
    for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
  }
  std::vector<int32_t> next(vertexCount, -1);
  for (const auto& [edge, count] : directed) {
    if (count != 1) throw std::logic_error("boundaryLoops: a directed edge is used twice");
    if (directed.count({edge.second, edge.first})) continue;
    if (next[edge.first] >= 0) {
      throw std::logic_error("boundaryLoops: vertex " + std::to_string(edge.first) +
                             " is on two boundary fans");
    }
    next[edge.first] = edge.second;
  }
  std::vector<std::vector<int32_t>> loops;
  std::vector<bool> seen(vertexCount, false);
  for (size_t start = 0; start < vertexCount; ++start) {
    if (next[start] < 0 || seen[start]) continue;
    std::vector<int32_t> loop;
    for (auto v = static_cast<int32_t>(start); !seen[v]; v = next[v]) {
      seen[v] = true;
      loop.push_back(v);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<int32_t> dropUnusedVertices(EditableMesh& mesh) {
  std::vector<int32_t> newIndex(mesh.positions.size(), -1);
  for (const Triangle& t : mesh.triangles) {
    for (int32_t v : t) newIndex[v] = 0;
  }
  std::vector<Vec3d> positions;
  for (size_t i = 0; i < newIndex.size(); ++i) {
    if (newIndex[i] < 0) continue;
    newIndex[i] = static_cast<int32_t>(positions.size());
    positions.push_back(mesh.positions[i]);
  }
  for (Triangle& t : mesh.triangles) {
    for (int32_t& v : t) v = newIndex[v];
  }
  mesh.positions.swap(positions);
  return newIndex;
}

std::vector<int32_t> openHoleAlongRim(EditableMesh& mesh, const std::function<bool(Vec3d)>& cut,
                                      const std::vector<Vec3d>& rimPoints, Vec3d outward) {
  if (rimPoints.size() < 3) throw std::logic_error("openHoleAlongRim: a rim needs at least 3 points");
  std::set<int32_t> cutVertices;
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    if (cut(mesh.positions[v])) cutVertices.insert(static_cast<int32_t>(v));
  }
  const auto loopsBefore = boundaryLoops(mesh.positions.size(), mesh.triangles).size();
  std::vector<Triangle> kept;
  std::set<int32_t> touched;
  for (const Triangle& t : mesh.triangles) {
    if (cutVertices.count(t[0]) || cutVertices.count(t[1]) || cutVertices.count(t[2])) {
      touched.insert(t.begin(), t.end());
    } else {
      kept.push_back(t);
    }
  }
  removeHangingTriangles(kept, touched);
  mesh.triangles.swap(kept);

  // The new loop is the one boundary loop more than before; it is the one nearest the rim.
  const auto loops = boundaryLoops(mesh.positions.size(), mesh.triangles);
  if (loops.size() != loopsBefore + 1) {
    throw std::logic_error("openHoleAlongRim: the cut left " + std::to_string(loops.size()) +
                           " boundary loops, expected " + std::to_string(loopsBefore + 1));
  }
  const std::vector<int32_t>* cutLoop = nullptr;
  double nearest = 1e300;
  for (const auto& loop : loops) {
    for (int32_t v : loop) {
      const double distance = length(mesh.positions[v] - rimPoints[0]);
      if (distance < nearest) nearest = distance, cutLoop = &loop;
    }
  }
  // The cut loop runs clockwise seen from outside (the hole on its right); the rim must run the same way.
  std::vector<Vec3d> a;
  for (int32_t v : *cutLoop) a.push_back(mesh.positions[v]);
  std::vector<int32_t> rim;
  for (const Vec3d& p : rimPoints) {
    rim.push_back(static_cast<int32_t>(mesh.positions.size()));
    mesh.positions.push_back(p);
  }
  std::vector<int32_t> b = rim;
  std::vector<Vec3d> bPoints = rimPoints;
  if ((signedArea(a, outward) < 0) != (signedArea(bPoints, outward) < 0)) {
    std::reverse(b.begin() + 1, b.end());
    std::reverse(bPoints.begin() + 1, bPoints.end());
  }
  // Start the cut loop at its vertex nearest the rim's first point, then zip by arc-length fraction.
  std::vector<int32_t> aLoop = *cutLoop;
  size_t start = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (length(a[i] - bPoints[0]) < length(a[start] - bPoints[0])) start = i;
  }
  std::rotate(aLoop.begin(), aLoop.begin() + static_cast<long>(start), aLoop.end());
  std::rotate(a.begin(), a.begin() + static_cast<long>(start), a.end());
  const std::vector<double> sa = arcLengthFractions(a), sb = arcLengthFractions(bPoints);
  const size_t n = aLoop.size(), m = b.size();
  size_t i = 0, j = 0;
  while (i < n || j < m) {
    const bool advanceA = j == m || (i < n && sa[i + 1] <= sb[j + 1]);
    if (advanceA) {
      mesh.triangles.push_back({aLoop[(i + 1) % n], aLoop[i], b[j % m]});
      ++i;
    } else {
      mesh.triangles.push_back({aLoop[i % n], b[j], b[(j + 1) % m]});
      ++j;
    }
  }
  return rim;
}

}  // namespace n3dmm
