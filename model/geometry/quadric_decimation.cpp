#include "model/geometry/quadric_decimation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>

namespace n3dmm {
namespace {

using Vec3 = std::array<double, 3>;

Vec3 subtract(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

// Symmetric 4x4 error quadric stored as its 10 upper-triangle entries.
struct Quadric {
  std::array<double, 10> q{};

  void addPlane(const Vec3& unitNormal, double offset, double weight) {
    const double a = unitNormal[0], b = unitNormal[1], c = unitNormal[2], d = offset;
    const std::array<double, 10> terms = {a * a, a * b, a * c, a * d, b * b, b * c, b * d, c * c, c * d, d * d};
    for (size_t i = 0; i < 10; ++i) q[i] += weight * terms[i];
  }
  void add(const Quadric& other) {
    for (size_t i = 0; i < 10; ++i) q[i] += other.q[i];
  }
  double error(const Vec3& p) const {
    const double x = p[0], y = p[1], z = p[2];
    return q[0] * x * x + 2 * q[1] * x * y + 2 * q[2] * x * z + 2 * q[3] * x + q[4] * y * y + 2 * q[5] * y * z +
           2 * q[6] * y + q[7] * z * z + 2 * q[8] * z + q[9];
  }
};

struct Candidate {
  double cost;
  int32_t removed;  // vertex that disappears
  int32_t kept;     // vertex it collapses onto
  uint32_t removedVersion;
  uint32_t keptVersion;
};

// Lowest cost first; equal costs by vertex indices, so the order never depends on heap internals.
struct CandidateAfter {
  bool operator()(const Candidate& a, const Candidate& b) const {
    if (a.cost != b.cost) return a.cost > b.cost;
    if (a.removed != b.removed) return a.removed > b.removed;
    return a.kept > b.kept;
  }
};

// Boundary edges resist collapse as strongly as a few faces would: mouth and eye rims keep their shape.
constexpr double kBoundaryPlaneWeight = 10.0;
// A collapse may rotate a surviving triangle's normal by at most about 78 degrees.
constexpr double kMinimumNormalCosine = 0.2;

class Decimator {
 public:
  Decimator(const Mesh& mesh, const std::vector<int32_t>& componentOfVertex)
      : triangles_(mesh.triangles), component_(componentOfVertex) {
    const size_t vertexCount = mesh.vertexCount();
    positions_.resize(vertexCount);
    for (size_t v = 0; v < vertexCount; ++v) {
      for (int c = 0; c < 3; ++c) positions_[v][c] = mesh.positions[3 * v + c];
    }
    triangleAlive_.assign(triangles_.size(), true);
    vertexTriangles_.resize(vertexCount);
    for (size_t t = 0; t < triangles_.size(); ++t) {
      for (int32_t v : triangles_[t]) vertexTriangles_[v].push_back(static_cast<int32_t>(t));
    }
    vertexAlive_.assign(vertexCount, true);
    version_.assign(vertexCount, 0);
    computeQuadrics();
  }

  DecimationResult run(int factor, int minimumPerComponent) {
    int32_t componentCount = 0;
    for (int32_t label : component_) componentCount = std::max(componentCount, label + 1);
    std::vector<size_t> sizes(componentCount, 0);
    for (int32_t label : component_) ++sizes[label];
    remaining_ = sizes;
    target_.resize(componentCount);
    for (int32_t c = 0; c < componentCount; ++c) {
      const size_t share = (sizes[c] + static_cast<size_t>(factor) - 1) / static_cast<size_t>(factor);
      target_[c] = std::max(share, std::min(sizes[c], static_cast<size_t>(minimumPerComponent)));
    }

    // Strict checks first; if candidates run out before the targets are met, relax them so the requested
    // size is still reached (a rare fold on a tiny part beats a level that is far too large).
    for (int strictness : {2, 1, 0}) {
      strictness_ = strictness;
      seedQueue();
      drainQueue();
      if (targetsMet()) break;
    }
    return result();
  }

 private:
  void computeQuadrics() {
    quadrics_.assign(positions_.size(), Quadric{});
    for (const Triangle& t : triangles_) {
      const Vec3 normal = cross(subtract(positions_[t[1]], positions_[t[0]]), subtract(positions_[t[2]], positions_[t[0]]));
      const double length = norm(normal);
      if (length <= 0.0) continue;
      const Vec3 unit = {normal[0] / length, normal[1] / length, normal[2] / length};
      const double offset = -dot(unit, positions_[t[0]]);
      for (int32_t v : t) quadrics_[v].addPlane(unit, offset, 1.0);
    }
    // Constraint planes through boundary edges, perpendicular to their triangle.
    for (size_t t = 0; t < triangles_.size(); ++t) {
      const Triangle& tri = triangles_[t];
      const Vec3 faceNormal =
          cross(subtract(positions_[tri[1]], positions_[tri[0]]), subtract(positions_[tri[2]], positions_[tri[0]]));
      for (int k = 0; k < 3; ++k) {
        const int32_t a = tri[k], b = tri[(k + 1) % 3];
        if (trianglesOnEdge(a, b) != 1) continue;
        Vec3 planeNormal = cross(subtract(positions_[b], positions_[a]), faceNormal);
        const double length = norm(planeNormal);
        if (length <= 0.0) continue;
        for (double& x : planeNormal) x /= length;
        const double offset = -dot(planeNormal, positions_[a]);
        quadrics_[a].addPlane(planeNormal, offset, kBoundaryPlaneWeight);
        quadrics_[b].addPlane(planeNormal, offset, kBoundaryPlaneWeight);
      }
    }
  }

  int trianglesOnEdge(int32_t a, int32_t b) const {
    int count = 0;
    for (int32_t t : vertexTriangles_[a]) {
      if (!triangleAlive_[t]) continue;
      const Triangle& tri = triangles_[t];
      if (tri[0] == b || tri[1] == b || tri[2] == b) ++count;
    }
    return count;
  }

  void neighbours(int32_t v, std::vector<int32_t>& out) const {
    out.clear();
    for (int32_t t : vertexTriangles_[v]) {
      if (!triangleAlive_[t]) continue;
      for (int32_t w : triangles_[t]) {
        if (w != v) out.push_back(w);
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

  void pushEdge(int32_t a, int32_t b) {
    const Quadric combined = [&] {
      Quadric q = quadrics_[a];
      q.add(quadrics_[b]);
      return q;
    }();
    // Both directions are queued: when the cheaper one is refused, the other may still be valid.
    queue_.push({combined.error(positions_[b]), a, b, version_[a], version_[b]});
    queue_.push({combined.error(positions_[a]), b, a, version_[b], version_[a]});
  }

  void seedQueue() {
    queue_ = {};
    std::vector<int32_t> around;
    for (size_t v = 0; v < positions_.size(); ++v) {
      if (!vertexAlive_[v]) continue;
      neighbours(static_cast<int32_t>(v), around);
      for (int32_t w : around) {
        if (w > static_cast<int32_t>(v)) pushEdge(static_cast<int32_t>(v), w);
      }
    }
  }

  bool targetsMet() const {
    for (size_t c = 0; c < target_.size(); ++c) {
      if (remaining_[c] > target_[c]) return false;
    }
    return true;
  }

  // The link condition: the endpoints may share only the neighbours of their common triangles, else
  // the collapse pinches the surface into a non-manifold fin.
  bool keepsTopology(int32_t removed, int32_t kept) {
    neighbours(removed, scratchA_);
    neighbours(kept, scratchB_);
    size_t shared = 0;
    size_t i = 0, j = 0;
    while (i < scratchA_.size() && j < scratchB_.size()) {
      if (scratchA_[i] < scratchB_[j]) {
        ++i;
      } else if (scratchA_[i] > scratchB_[j]) {
        ++j;
      } else {
        ++shared;
        ++i;
        ++j;
      }
    }
    return shared <= static_cast<size_t>(trianglesOnEdge(removed, kept));
  }

  bool keepsOrientation(int32_t removed, int32_t kept) const {
    for (int32_t t : vertexTriangles_[removed]) {
      if (!triangleAlive_[t]) continue;
      const Triangle& tri = triangles_[t];
      if (tri[0] == kept || tri[1] == kept || tri[2] == kept) continue;
      std::array<Vec3, 3> corners = {positions_[tri[0]], positions_[tri[1]], positions_[tri[2]]};
      const Vec3 before = cross(subtract(corners[1], corners[0]), subtract(corners[2], corners[0]));
      for (int k = 0; k < 3; ++k) {
        if (tri[k] == removed) corners[k] = positions_[kept];
      }
      const Vec3 after = cross(subtract(corners[1], corners[0]), subtract(corners[2], corners[0]));
      const double lengths = norm(before) * norm(after);
      if (lengths <= 0.0 || dot(before, after) < kMinimumNormalCosine * lengths) return false;
    }
    return true;
  }

  void collapse(int32_t removed, int32_t kept) {
    for (int32_t t : vertexTriangles_[removed]) {
      if (!triangleAlive_[t]) continue;
      Triangle& tri = triangles_[t];
      if (tri[0] == kept || tri[1] == kept || tri[2] == kept) {
        triangleAlive_[t] = false;
        continue;
      }
      for (int32_t& v : tri) {
        if (v == removed) v = kept;
      }
      vertexTriangles_[kept].push_back(t);
    }
    vertexTriangles_[removed].clear();
    removeDuplicateTriangles(kept);
    vertexAlive_[removed] = false;
    --remaining_[component_[removed]];
    quadrics_[kept].add(quadrics_[removed]);
    ++version_[kept];
    ++version_[removed];

    // Drop dead entries so the incidence lists stay short on long runs.
    auto& incident = vertexTriangles_[kept];
    incident.erase(std::remove_if(incident.begin(), incident.end(), [&](int32_t t) { return !triangleAlive_[t]; }),
                   incident.end());
    std::vector<int32_t> around;
    neighbours(kept, around);
    for (int32_t w : around) pushEdge(kept, w);
  }

  // Two triangles over the same three vertices (either orientation) would make a fold: keep the first.
  void removeDuplicateTriangles(int32_t v) {
    auto& incident = vertexTriangles_[v];
    std::sort(incident.begin(), incident.end());
    incident.erase(std::unique(incident.begin(), incident.end()), incident.end());
    for (size_t i = 0; i < incident.size(); ++i) {
      if (!triangleAlive_[incident[i]]) continue;
      Triangle a = triangles_[incident[i]];
      std::sort(a.begin(), a.end());
      for (size_t j = i + 1; j < incident.size(); ++j) {
        if (!triangleAlive_[incident[j]]) continue;
        Triangle b = triangles_[incident[j]];
        std::sort(b.begin(), b.end());
        if (a == b) triangleAlive_[incident[j]] = false;
      }
    }
  }

  void drainQueue() {
    while (!queue_.empty() && !targetsMet()) {
      const Candidate candidate = queue_.top();
      queue_.pop();
      const int32_t removed = candidate.removed, kept = candidate.kept;
      if (!vertexAlive_[removed] || !vertexAlive_[kept]) continue;
      if (candidate.removedVersion != version_[removed] || candidate.keptVersion != version_[kept]) continue;
      const int32_t label = component_[removed];
      if (remaining_[label] <= target_[label]) continue;
      if (strictness_ >= 1 && !keepsTopology(removed, kept)) continue;
      if (strictness_ >= 2 && !keepsOrientation(removed, kept)) continue;
      collapse(removed, kept);
    }
  }

  DecimationResult result() const {
    DecimationResult out;
    std::vector<int32_t> newIndex(positions_.size(), -1);
    for (size_t v = 0; v < positions_.size(); ++v) {
      if (!vertexAlive_[v]) continue;
      newIndex[v] = static_cast<int32_t>(out.keptVertices.size());
      out.keptVertices.push_back(static_cast<int32_t>(v));
    }
    for (size_t t = 0; t < triangles_.size(); ++t) {
      if (!triangleAlive_[t]) continue;
      const Triangle& tri = triangles_[t];
      out.triangles.push_back({newIndex[tri[0]], newIndex[tri[1]], newIndex[tri[2]]});
    }
    return out;
  }

  std::vector<Vec3> positions_;
  std::vector<Triangle> triangles_;
  std::vector<bool> triangleAlive_;
  std::vector<std::vector<int32_t>> vertexTriangles_;
  std::vector<bool> vertexAlive_;
  std::vector<uint32_t> version_;
  std::vector<Quadric> quadrics_;
  const std::vector<int32_t>& component_;
  std::vector<size_t> remaining_;
  std::vector<size_t> target_;
  int strictness_ = 2;
  std::priority_queue<Candidate, std::vector<Candidate>, CandidateAfter> queue_;
  std::vector<int32_t> scratchA_;
  std::vector<int32_t> scratchB_;
};

}  // namespace

DecimationResult decimateByQuadricError(const Mesh& mesh, const std::vector<int32_t>& componentOfVertex,
                                        int factor, int minimumPerComponent) {
  if (factor < 1) throw std::invalid_argument("decimation factor must be >= 1, got " + std::to_string(factor));
  if (componentOfVertex.size() != mesh.vertexCount()) {
    throw std::invalid_argument("decimateByQuadricError: componentOfVertex has " +
                                std::to_string(componentOfVertex.size()) + " labels for " +
                                std::to_string(mesh.vertexCount()) + " vertices");
  }
  Decimator decimator(mesh, componentOfVertex);
  return decimator.run(factor, minimumPerComponent);
}

}  // namespace n3dmm
