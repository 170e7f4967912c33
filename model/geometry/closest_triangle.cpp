#include "model/geometry/closest_triangle.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace n3dmm {
namespace {

constexpr int32_t kLeafSize = 4;
// A median split halves every range, so the depth is at most log2(INT32_MAX) + 1 and the depth-first
// stack (at most one entry per level plus one) can never overflow this.
constexpr size_t kMaxStack = 64;
// Below this squared sine of the angle at corner a the triangle is narrower than 1e-10 of its edges,
// far under float resolution: its edges give the same answer without dividing by a vanishing area.
constexpr double kSliverSine2 = 1e-20;

using Vec3 = std::array<double, 3>;

Vec3 toDouble(const float* v) {
  return {v[0], v[1], v[2]};
}
Vec3 operator-(const Vec3& x, const Vec3& y) {
  return {x[0] - y[0], x[1] - y[1], x[2] - y[2]};
}
double dot(const Vec3& x, const Vec3& y) {
  return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
}
Vec3 cross(const Vec3& x, const Vec3& y) {
  return {x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]};
}

struct Weights {
  double u, v, w;
};

// Parameter in [0, 1] of the closest point on segment x + t (y - x); 0 for a zero-length segment.
double segmentParameter(const Vec3& p, const Vec3& x, const Vec3& y) {
  Vec3 d = y - x;
  double length2 = dot(d, d);
  if (!(length2 > 0)) return 0;
  return std::clamp(dot(p - x, d) / length2, 0.0, 1.0);
}

double squaredDistanceTo(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, const Weights& weights) {
  double sum = 0;
  for (int k = 0; k < 3; ++k) {
    double q = weights.u * a[k] + weights.v * b[k] + weights.w * c[k];
    sum += (p[k] - q) * (p[k] - q);
  }
  return sum;
}

// Degenerate triangles: the closest point lies on one of the edges; ab, bc, ca in that order win ties.
Weights closestOnEdges(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  double tab = segmentParameter(p, a, b);
  double tbc = segmentParameter(p, b, c);
  double tca = segmentParameter(p, c, a);
  const Weights candidates[3] = {{1 - tab, tab, 0}, {0, 1 - tbc, tbc}, {tca, 0, 1 - tca}};
  Weights nearest = candidates[0];
  double nearestDistance = squaredDistanceTo(p, a, b, c, nearest);
  for (int e = 1; e < 3; ++e) {
    double distance = squaredDistanceTo(p, a, b, c, candidates[e]);
    if (distance < nearestDistance) {
      nearestDistance = distance;
      nearest = candidates[e];
    }
  }
  return nearest;
}

// Real-Time Collision Detection 5.1.5. Edge parameters divide by the squared edge length itself rather
// than by Ericson's equivalent difference of dot products, which cancels badly for short edges far away.
Weights closestWeights(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 ab = b - a;
  Vec3 ac = c - a;
  double abab = dot(ab, ab);
  double acac = dot(ac, ac);
  Vec3 normal = cross(ab, ac);
  if (!(dot(normal, normal) > kSliverSine2 * abab * acac)) return closestOnEdges(p, a, b, c);

  Vec3 ap = p - a;
  double d1 = dot(ab, ap);
  double d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};

  Vec3 bp = p - b;
  double d3 = dot(ab, bp);
  double d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};

  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    double v = std::clamp(d1 / abab, 0.0, 1.0);
    return {1 - v, v, 0};
  }

  Vec3 cp = p - c;
  double d5 = dot(ab, cp);
  double d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};

  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    double w = std::clamp(d2 / acac, 0.0, 1.0);
    return {1 - w, 0, w};
  }

  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    Vec3 bc = c - b;
    double w = std::clamp(dot(bc, bp) / dot(bc, bc), 0.0, 1.0);
    return {0, 1 - w, w};
  }

  double denominator = va + vb + vc;
  if (!(denominator > 0)) return closestOnEdges(p, a, b, c);
  double v = vb / denominator;
  double w = vc / denominator;
  return {1 - v - w, v, w};
}

struct TrianglePoint {
  std::array<float, 3> barycentric;
  float squaredDistance;
};

// Clamps and renormalises the weights, then measures the distance to the point they actually describe.
TrianglePoint closestOnCorners(const Vec3& p, const float* a, const float* b, const float* c) {
  Vec3 va = toDouble(a);
  Vec3 vb = toDouble(b);
  Vec3 vc = toDouble(c);
  Weights weights = closestWeights(p, va, vb, vc);
  weights.u = std::max(weights.u, 0.0);
  weights.v = std::max(weights.v, 0.0);
  weights.w = std::max(weights.w, 0.0);
  // Clamping only raises weights that summed to 1, so the sum is at least 1.
  double sum = weights.u + weights.v + weights.w;
  weights.u /= sum;
  weights.v /= sum;
  weights.w /= sum;
  TrianglePoint result;
  result.barycentric = {static_cast<float>(weights.u), static_cast<float>(weights.v),
                        static_cast<float>(weights.w)};
  result.squaredDistance = static_cast<float>(squaredDistanceTo(p, va, vb, vc, weights));
  assert(std::fabs(result.barycentric[0] + result.barycentric[1] + result.barycentric[2] - 1.0f) < 1e-6f &&
         "closestOnCorners: barycentric weights must sum to 1");
  return result;
}

// Box tests run in the query's innermost loop, where a mispredicted branch costs more than the test
// itself. These forms compile to minss/maxss; std::max does not always (its result for -0.0 differs).
float lesserOf(float x, float y) {
  return x < y ? x : y;
}
float greaterOf(float x, float y) {
  return x > y ? x : y;
}

// In float, since the query and the bounds are floats: each gap is rounded once, so the result is within
// 3e-7 relative of the exact distance, which the query's pruning margin allows for.
float squaredDistanceToBox(const std::array<float, 3>& p, const std::array<float, 3>& boxMin,
                           const std::array<float, 3>& boxMax) {
  float sum = 0;
  for (int k = 0; k < 3; ++k) {
    float gap = greaterOf(boxMin[k] - p[k], p[k] - boxMax[k]);
    // max(gap, 0), exactly (doubling and halving are exact): against a literal 0 the compiler branches
    // around the square instead.
    float outside = 0.5f * (gap + std::fabs(gap));
    sum += outside * outside;
  }
  return sum;
}

std::string formatPoint(const float* v) {
  return "(" + std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " + std::to_string(v[2]) + ")";
}

// Refuses more triangles than int32 slots can index, corner indices outside the vertices and non-finite
// corner coordinates, in triangle and corner order.
void checkTriangles(const float* positions, size_t vertexCount, const std::vector<Triangle>& triangles) {
  if (triangles.size() > static_cast<size_t>(std::numeric_limits<int32_t>::max())) {
    throw std::runtime_error("ClosestTriangleTree: expected at most " +
                             std::to_string(std::numeric_limits<int32_t>::max()) + " triangles, got " +
                             std::to_string(triangles.size()));
  }
  if (positions == nullptr) vertexCount = 0;
  const int32_t triangleTotal = static_cast<int32_t>(triangles.size());
  for (int32_t t = 0; t < triangleTotal; ++t) {
    for (int k = 0; k < 3; ++k) {
      int32_t vertex = triangles[t][k];
      if (vertex < 0 || static_cast<size_t>(vertex) >= vertexCount) {
        throw std::runtime_error("ClosestTriangleTree: triangle " + std::to_string(t) + " corner " +
                                 std::to_string(k) + ": expected a vertex index in [0, " +
                                 std::to_string(vertexCount) + "), got " + std::to_string(vertex));
      }
      const float* v = positions + 3 * static_cast<size_t>(vertex);
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
        throw std::runtime_error("ClosestTriangleTree: vertex " + std::to_string(vertex) + " (triangle " +
                                 std::to_string(t) + " corner " + std::to_string(k) +
                                 "): expected finite coordinates, got " + formatPoint(v));
      }
    }
  }
}

// The caller's triangles read through their vertex indices: coordinate `axis` of corner `corner`.
struct CornerCoordinates {
  const float* positions;
  const std::vector<Triangle>& triangles;

  float operator()(int32_t triangle, int corner, int axis) const {
    return positions[3 * static_cast<size_t>(triangles[triangle][corner]) + axis];
  }
};

// Corner sums stand in for centroids: the factor 3 does not change the order along an axis.
std::vector<std::array<float, 3>> cornerSums(const CornerCoordinates& coordinate) {
  std::vector<std::array<float, 3>> centroid(coordinate.triangles.size());
  const int32_t triangleTotal = static_cast<int32_t>(coordinate.triangles.size());
  for (int32_t t = 0; t < triangleTotal; ++t) {
    for (int c = 0; c < 3; ++c)
      centroid[t][c] = coordinate(t, 0, c) + coordinate(t, 1, c) + coordinate(t, 2, c);
  }
  return centroid;
}

struct RangeBounds {
  std::array<float, 3> boxMin, boxMax;            // of the triangles' corners: the node's box
  std::array<float, 3> centroidMin, centroidMax;  // of their centroids: these choose the split axis
};

// The bounds of the triangles order[begin, end).
RangeBounds boundsOf(const CornerCoordinates& coordinate, const std::vector<std::array<float, 3>>& centroid,
                     const std::vector<int32_t>& order, int32_t begin, int32_t end) {
  RangeBounds bounds;
  for (int c = 0; c < 3; ++c) {
    bounds.boxMin[c] = bounds.centroidMin[c] = std::numeric_limits<float>::infinity();
    bounds.boxMax[c] = bounds.centroidMax[c] = -std::numeric_limits<float>::infinity();
  }
  for (int32_t i = begin; i < end; ++i) {
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) {
        bounds.boxMin[c] = std::min(bounds.boxMin[c], coordinate(order[i], k, c));
        bounds.boxMax[c] = std::max(bounds.boxMax[c], coordinate(order[i], k, c));
      }
      bounds.centroidMin[c] = std::min(bounds.centroidMin[c], centroid[order[i]][c]);
      bounds.centroidMax[c] = std::max(bounds.centroidMax[c], centroid[order[i]][c]);
    }
  }
  return bounds;
}

// The axis along which the centroids spread widest; the lowest such axis on a tie.
int widestAxis(const RangeBounds& bounds) {
  int axis = 0;
  for (int c = 1; c < 3; ++c) {
    if (bounds.centroidMax[c] - bounds.centroidMin[c] > bounds.centroidMax[axis] - bounds.centroidMin[axis])
      axis = c;
  }
  return axis;
}

// Splits order[begin, end) at `middle` by centroid along `axis`: the median goes to `middle`, the lesser
// triangles before it. The index breaks ties so that the split, and with it the whole tree, is a function of
// the input alone and not of the standard library's selection algorithm.
void partitionAtMedian(std::vector<int32_t>& order, int32_t begin, int32_t middle, int32_t end,
                       const std::vector<std::array<float, 3>>& centroid, int axis) {
  std::nth_element(order.begin() + begin, order.begin() + middle, order.begin() + end,
                   [&](int32_t x, int32_t y) {
                     if (centroid[x][axis] != centroid[y][axis]) return centroid[x][axis] < centroid[y][axis];
                     return x < y;
                   });
}

// The 9 corner coordinates of each triangle, slot by slot, so that a leaf reads its triangles contiguously.
std::vector<float> cornersInSlotOrder(const CornerCoordinates& coordinate,
                                      const std::vector<int32_t>& order) {
  std::vector<float> corners(9 * order.size());
  for (size_t slot = 0; slot < order.size(); ++slot) {
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c) corners[9 * slot + 3 * k + c] = coordinate(order[slot], k, c);
    }
  }
  return corners;
}

// A computed closest point is a convex combination rounded in double: it can leave the box of its
// corners by a few units in the last place of the largest coordinate. 1e-12 is a wide margin over that.
double roundingSlackFor(const std::array<float, 3>& rootMin, const std::array<float, 3>& rootMax) {
  double largest = 0;
  for (int c = 0; c < 3; ++c) {
    largest = std::max(
        {largest, std::fabs(static_cast<double>(rootMin[c])), std::fabs(static_cast<double>(rootMax[c]))});
  }
  return 1e-12 * largest;
}

}  // namespace

ClosestPoint closestPointOnTriangle(const std::array<float, 3>& point, const std::array<float, 3>& a,
                                    const std::array<float, 3>& b, const std::array<float, 3>& c) {
  TrianglePoint nearest = closestOnCorners(toDouble(point.data()), a.data(), b.data(), c.data());
  ClosestPoint result;
  result.barycentric = nearest.barycentric;
  result.squaredDistance = nearest.squaredDistance;
  return result;
}

ClosestTriangleTree::ClosestTriangleTree(const float* positions, size_t vertexCount,
                                         std::vector<Triangle> triangles) {
  checkTriangles(positions, vertexCount, triangles);
  if (triangles.empty()) return;

  const CornerCoordinates coordinate{positions, triangles};
  const std::vector<std::array<float, 3>> centroid = cornerSums(coordinate);
  std::vector<int32_t> order(triangles.size());
  std::iota(order.begin(), order.end(), 0);

  struct Range {
    int32_t node, begin, end;
  };
  std::vector<Range> pending = {{0, 0, static_cast<int32_t>(triangles.size())}};
  nodes_.push_back(Node{});
  while (!pending.empty()) {
    const Range range = pending.back();
    pending.pop_back();
    const RangeBounds bounds = boundsOf(coordinate, centroid, order, range.begin, range.end);
    Node node{};
    node.boxMin = bounds.boxMin;
    node.boxMax = bounds.boxMax;
    const int32_t count = range.end - range.begin;
    if (count <= kLeafSize) {
      node.first = range.begin;
      node.count = count;
      nodes_[range.node] = node;
      continue;
    }
    const int32_t middle = range.begin + count / 2;
    partitionAtMedian(order, range.begin, middle, range.end, centroid, widestAxis(bounds));
    node.first = static_cast<int32_t>(nodes_.size());
    node.count = 0;
    nodes_[range.node] = node;
    nodes_.push_back(Node{});
    nodes_.push_back(Node{});
    pending.push_back({node.first + 1, middle, range.end});
    pending.push_back({node.first, range.begin, middle});
  }

  corners_ = cornersInSlotOrder(coordinate, order);
  triangleOfSlot_ = std::move(order);
  roundingSlack_ = roundingSlackFor(nodes_[0].boxMin, nodes_[0].boxMax);
}

ClosestPoint ClosestTriangleTree::closest(const std::array<float, 3>& point) const {
  if (triangleOfSlot_.empty())
    throw std::logic_error("ClosestTriangleTree::closest: the tree has no triangles");
  if (!std::isfinite(point[0]) || !std::isfinite(point[1]) || !std::isfinite(point[2])) {
    throw std::runtime_error("ClosestTriangleTree::closest: expected a finite query point, got " +
                             formatPoint(point.data()));
  }
  const Vec3 p = toDouble(point.data());
  ClosestPoint best;
  best.squaredDistance = std::numeric_limits<float>::infinity();
  // A box is skipped only when every triangle inside must come out strictly farther than the best so far
  // even after rounding, so the result equals a brute-force scan, tie-breaking included. 1e-5 relative
  // covers the float box distance (3e-7) and the float triangle distances (6e-8).
  double pruneBound = std::numeric_limits<double>::infinity();

  struct Pending {
    int32_t node;
    float squaredDistance;  // from the query to the node's box
  };
  std::array<Pending, kMaxStack> stack;
  size_t stackSize = 0;
  stack[stackSize++] = {0, squaredDistanceToBox(point, nodes_[0].boxMin, nodes_[0].boxMax)};
  while (stackSize > 0) {
    const Pending pending = stack[--stackSize];
    if (pending.squaredDistance > pruneBound) continue;
    const Node& node = nodes_[pending.node];
    if (node.count > 0) {
      for (int32_t slot = node.first; slot < node.first + node.count; ++slot) {
        const float* corners = &corners_[9 * static_cast<size_t>(slot)];
        // The triangle's own box rejects most leaf members without the divisions of the exact test.
        std::array<float, 3> cornerMin, cornerMax;
        for (int k = 0; k < 3; ++k) {
          cornerMin[k] = lesserOf(lesserOf(corners[k], corners[3 + k]), corners[6 + k]);
          cornerMax[k] = greaterOf(greaterOf(corners[k], corners[3 + k]), corners[6 + k]);
        }
        if (squaredDistanceToBox(point, cornerMin, cornerMax) > pruneBound) continue;
        TrianglePoint candidate = closestOnCorners(p, corners, corners + 3, corners + 6);
        int32_t triangle = triangleOfSlot_[slot];
        if (best.triangle < 0 || candidate.squaredDistance < best.squaredDistance ||
            (candidate.squaredDistance == best.squaredDistance && triangle < best.triangle)) {
          best.triangle = triangle;
          best.barycentric = candidate.barycentric;
          best.squaredDistance = candidate.squaredDistance;
          double margin = std::sqrt(static_cast<double>(best.squaredDistance)) * (1 + 1e-5) + roundingSlack_;
          pruneBound = margin * margin;
        }
      }
      continue;
    }
    // Depth first with the nearer child on top: it usually holds the answer and tightens the bound soonest.
    // Which child is nearer is a coin flip the branch predictor cannot learn, so the order and the pushes
    // are selected arithmetically.
    const float leftDistance =
        squaredDistanceToBox(point, nodes_[node.first].boxMin, nodes_[node.first].boxMax);
    const float rightDistance =
        squaredDistanceToBox(point, nodes_[node.first + 1].boxMin, nodes_[node.first + 1].boxMax);
    const int32_t rightIsNearer = rightDistance < leftDistance;
    const Pending nearer = {node.first + rightIsNearer, lesserOf(leftDistance, rightDistance)};
    const Pending farther = {node.first + 1 - rightIsNearer, greaterOf(leftDistance, rightDistance)};
    assert(stackSize + 2 <= kMaxStack && "ClosestTriangleTree::closest: traversal stack overflow");
    stack[stackSize] = farther;
    stackSize += farther.squaredDistance <= pruneBound;
    stack[stackSize] = nearer;
    stackSize += nearer.squaredDistance <= pruneBound;
  }
  return best;
}

}  // namespace n3dmm
