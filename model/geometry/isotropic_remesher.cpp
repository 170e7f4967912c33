#include "model/geometry/isotropic_remesher.h"

// GCC 12 sees OpenMesh's property arrays of double vectors as maybe uninitialised when it inlines their
// growth (a false positive inside OpenMesh's headers), so that one warning is off in this file.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <cmath>
#include <stdexcept>
#include <string>

namespace n3dmm {
namespace {

struct RemeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using Surface = OpenMesh::TriMesh_ArrayKernelT<RemeshTraits>;
using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

// Botsch and Kobbelt's thresholds, relative to the target length.
constexpr double kSplitAbove = 4.0 / 3.0;
constexpr double kCollapseBelow = 4.0 / 5.0;
// A flip or collapse may not turn a triangle further than this from its neighbours' facing (cosine).
constexpr double kMinNormalAgreement = 0.5;

Vec3d toVec(const Surface::Point& p) {
  return {p[0], p[1], p[2]};
}
Surface::Point toPoint(Vec3d p) {
  return {p.x, p.y, p.z};
}

Vec3d triangleNormal(Vec3d a, Vec3d b, Vec3d c) {
  return cross(b - a, c - a);
}

double cosine(Vec3d a, Vec3d b) {
  const double la = length(a), lb = length(b);
  return la > 0 && lb > 0 ? dot(a, b) / (la * lb) : -1;
}

class Remesher {
 public:
  Remesher(const std::vector<Vec3d>& positions, const std::vector<Triangle>& triangles,
           const std::vector<bool>& locked, const RemeshOptions& options)
      : options_(options) {
    mesh_.request_vertex_status();
    mesh_.request_edge_status();
    mesh_.request_face_status();
    mesh_.add_property(source_);
    for (size_t i = 0; i < positions.size(); ++i) {
      const VertexHandle v = mesh_.add_vertex(toPoint(positions[i]));
      mesh_.property(source_, v) = locked[i] ? static_cast<int32_t>(i) : -1;
    }
    for (size_t t = 0; t < triangles.size(); ++t) {
      for (int32_t index : triangles[t]) {
        if (index < 0 || static_cast<size_t>(index) >= positions.size()) {
          throw std::invalid_argument("remeshIsotropically: triangle " + std::to_string(t) + " has vertex " +
                                      std::to_string(index) + ", expected < " +
                                      std::to_string(positions.size()));
        }
      }
      const FaceHandle f = mesh_.add_face(VertexHandle(triangles[t][0]), VertexHandle(triangles[t][1]),
                                          VertexHandle(triangles[t][2]));
      if (!f.is_valid()) {
        throw std::invalid_argument("remeshIsotropically: triangle " + std::to_string(t) +
                                    " makes the mesh non-manifold or inconsistently oriented");
      }
    }
  }

  void run() {
    for (int iteration = 0; iteration < options_.iterations; ++iteration) {
      splitLongEdges();
      collapseShortEdges();
      flipTowardsRegularValence();
      for (int k = 0; k < options_.relaxationsPerIteration; ++k) relaxTangentially();
    }
    for (int k = 0; k < options_.finalPasses; ++k) {
      flipTowardsDelaunay();
      removeSlivers();
      relaxTangentially();
    }
    mesh_.garbage_collection();
  }

  RemeshedSurface result() const {
    RemeshedSurface surface;
    for (const VertexHandle v : mesh_.vertices()) {
      surface.positions.push_back(toVec(mesh_.point(v)));
      surface.lockedSource.push_back(mesh_.property(source_, v));
    }
    for (const FaceHandle f : mesh_.faces()) {
      Triangle t{};
      int k = 0;
      for (const VertexHandle v : mesh_.fv_range(f)) t[k++] = v.idx();
      surface.triangles.push_back(t);
    }
    return surface;
  }

 private:
  Vec3d at(VertexHandle v) const { return toVec(mesh_.point(v)); }
  // Whether an edge between a and b would join two locked vertices that must stay apart.
  bool mustStayApart(VertexHandle a, VertexHandle b) const {
    const int32_t sa = mesh_.property(source_, a), sb = mesh_.property(source_, b);
    return options_.keepApart && sa >= 0 && sb >= 0 && options_.keepApart(sa, sb);
  }
  bool movable(VertexHandle v) const { return mesh_.property(source_, v) < 0 && !mesh_.is_boundary(v); }
  double targetBetween(Vec3d a, Vec3d b) const { return options_.targetEdgeLength((a + b) * 0.5); }

  std::vector<EdgeHandle> liveEdges() const {
    std::vector<EdgeHandle> edges;
    for (const EdgeHandle e : mesh_.edges()) edges.push_back(e);
    return edges;
  }

  void splitLongEdges() {
    for (int pass = 0; pass < 8; ++pass) {
      bool changed = false;
      for (const EdgeHandle e : liveEdges()) {
        if (mesh_.status(e).deleted() || mesh_.is_boundary(e)) continue;
        const HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
        const Vec3d a = at(mesh_.from_vertex_handle(h)), b = at(mesh_.to_vertex_handle(h));
        const bool apart = mustStayApart(mesh_.from_vertex_handle(h), mesh_.to_vertex_handle(h));
        if (!apart && length(b - a) <= kSplitAbove * targetBetween(a, b)) continue;
        const VertexHandle middle = mesh_.add_vertex(toPoint(options_.project((a + b) * 0.5)));
        mesh_.property(source_, middle) = -1;
        mesh_.split(e, middle);
        changed = true;
      }
      if (!changed) return;
    }
  }

  // Whether moving v0 onto v1 keeps every remaining triangle around v0 facing as before and every new
  // edge short enough.
  bool collapseKeepsShape(HalfedgeHandle h, double agreement = kMinNormalAgreement) const {
    const VertexHandle v0 = mesh_.from_vertex_handle(h), v1 = mesh_.to_vertex_handle(h);
    const Vec3d p1 = at(v1);
    for (const VertexHandle w : mesh_.vv_range(v0)) {
      if (w == v1) continue;
      if (length(at(w) - p1) > kSplitAbove * targetBetween(at(w), p1) || mustStayApart(w, v1)) return false;
    }
    for (const FaceHandle f : mesh_.vf_range(v0)) {
      Vec3d before[3], after[3];
      int k = 0;
      bool hasV1 = false;
      for (const VertexHandle v : mesh_.fv_range(f)) {
        hasV1 = hasV1 || v == v1;
        before[k] = at(v);
        after[k] = v == v0 ? p1 : at(v);
        ++k;
      }
      if (hasV1) continue;  // removed by the collapse
      const Vec3d n0 = triangleNormal(before[0], before[1], before[2]);
      const Vec3d n1 = triangleNormal(after[0], after[1], after[2]);
      if (cosine(n0, n1) < agreement) return false;
    }
    return true;
  }

  void collapseShortEdges() {
    for (int pass = 0; pass < 8; ++pass) {
      bool changed = false;
      for (const EdgeHandle e : liveEdges()) {
        if (mesh_.status(e).deleted()) continue;
        const HalfedgeHandle h0 = mesh_.halfedge_handle(e, 0);
        const Vec3d a = at(mesh_.from_vertex_handle(h0)), b = at(mesh_.to_vertex_handle(h0));
        if (length(b - a) >= kCollapseBelow * targetBetween(a, b)) continue;
        for (const HalfedgeHandle h : {h0, mesh_.halfedge_handle(e, 1)}) {
          if (!movable(mesh_.from_vertex_handle(h)) || !mesh_.is_collapse_ok(h) || !collapseKeepsShape(h))
            continue;
          mesh_.collapse(h);
          changed = true;
          break;
        }
      }
      if (!changed) return;
    }
  }

  int valenceTarget(VertexHandle v) const { return mesh_.is_boundary(v) ? 4 : 6; }

  // The two triangles of edge e after a flip keep facing as the two before.
  bool flipKeepsShape(EdgeHandle e, double agreement = kMinNormalAgreement) const {
    const HalfedgeHandle h = mesh_.halfedge_handle(e, 0), o = mesh_.halfedge_handle(e, 1);
    if (mustStayApart(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)),
                      mesh_.to_vertex_handle(mesh_.next_halfedge_handle(o)))) {
      return false;
    }
    const Vec3d a = at(mesh_.to_vertex_handle(h)), b = at(mesh_.to_vertex_handle(o));
    const Vec3d c = at(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
    const Vec3d d = at(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(o)));
    // Before: (b, a, c) and (a, b, d); after: (c, d, a)... written so that both keep the orientation.
    const Vec3d before = triangleNormal(b, a, c) + triangleNormal(a, b, d);
    const Vec3d n1 = triangleNormal(d, c, b), n2 = triangleNormal(c, d, a);
    return cosine(n1, before) > agreement && cosine(n2, before) > agreement && cosine(n1, n2) > agreement;
  }

  void flipTowardsRegularValence() {
    for (const EdgeHandle e : liveEdges()) {
      if (mesh_.status(e).deleted() || mesh_.is_boundary(e) || !mesh_.is_flip_ok(e)) continue;
      const HalfedgeHandle h = mesh_.halfedge_handle(e, 0), o = mesh_.halfedge_handle(e, 1);
      const VertexHandle a = mesh_.to_vertex_handle(h), b = mesh_.to_vertex_handle(o);
      const VertexHandle c = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h));
      const VertexHandle d = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(o));
      auto deviation = [&](VertexHandle v, int change) {
        return std::abs(static_cast<int>(mesh_.valence(v)) + change - valenceTarget(v));
      };
      const int before = deviation(a, 0) + deviation(b, 0) + deviation(c, 0) + deviation(d, 0);
      const int after = deviation(a, -1) + deviation(b, -1) + deviation(c, 1) + deviation(d, 1);
      if (after < before && flipKeepsShape(e)) mesh_.flip(e);
    }
  }

  static double angleAt(Vec3d apex, Vec3d p, Vec3d q) {
    return std::acos(std::max(-1.0, std::min(1.0, cosine(p - apex, q - apex))));
  }

  // Flips edges whose opposite angles sum past pi: the flip raises the smallest angle of the pair.
  void flipTowardsDelaunay() {
    constexpr double kPi = 3.14159265358979323846;
    for (const EdgeHandle e : liveEdges()) {
      if (mesh_.status(e).deleted() || mesh_.is_boundary(e) || !mesh_.is_flip_ok(e)) continue;
      const HalfedgeHandle h = mesh_.halfedge_handle(e, 0), o = mesh_.halfedge_handle(e, 1);
      const Vec3d a = at(mesh_.to_vertex_handle(h)), b = at(mesh_.to_vertex_handle(o));
      const Vec3d c = at(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
      const Vec3d d = at(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(o)));
      if (angleAt(c, a, b) + angleAt(d, a, b) > kPi + 1e-9 && flipKeepsShape(e)) mesh_.flip(e);
    }
  }

  // Where curvature blocks the Delaunay flips, a sliver can remain: a needle (one short edge) loses that
  // edge, a cap (one wide angle) has its long edge flipped.
  void removeSlivers() {
    // A sliver is worse than a sharper turn between neighbours, so the facing test is looser here.
    constexpr double kSliverAngle = 18, kCapAngle = 110, kSliverAgreement = 0.1;
    constexpr double kDegree = 3.14159265358979323846 / 180;
    std::vector<FaceHandle> faces;
    for (const FaceHandle f : mesh_.faces()) faces.push_back(f);
    for (const FaceHandle f : faces) {
      if (mesh_.status(f).deleted()) continue;
      HalfedgeHandle shortest, longest;
      double shortLength = 1e300, longLength = -1, smallest = 180, widest = 0;
      for (const HalfedgeHandle h : mesh_.fh_range(f)) {
        const Vec3d a = at(mesh_.from_vertex_handle(h)), b = at(mesh_.to_vertex_handle(h));
        const Vec3d c = at(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
        const double edge = length(b - a), opposite = angleAt(c, a, b) / kDegree;
        if (edge < shortLength) shortLength = edge, shortest = h;
        if (edge > longLength) longLength = edge, longest = h;
        smallest = std::min(smallest, opposite);
        widest = std::max(widest, opposite);
      }
      if (smallest >= kSliverAngle) continue;
      if (widest > kCapAngle) {
        const EdgeHandle e = mesh_.edge_handle(longest);
        if (!mesh_.is_boundary(e) && mesh_.is_flip_ok(e) && flipKeepsShape(e, kSliverAgreement))
          mesh_.flip(e);
        continue;
      }
      for (const HalfedgeHandle h : {shortest, mesh_.opposite_halfedge_handle(shortest)}) {
        if (!movable(mesh_.from_vertex_handle(h)) || !mesh_.is_collapse_ok(h) ||
            !collapseKeepsShape(h, kSliverAgreement)) {
          continue;
        }
        mesh_.collapse(h);
        break;
      }
    }
  }

  // Moves every free vertex towards the centroid of its neighbours within its tangent plane, then back
  // onto the reference surface. Jacobi style (all from the old positions), so the vertex order is moot.
  void relaxTangentially() {
    std::vector<Vec3d> moved(mesh_.n_vertices());
    for (const VertexHandle v : mesh_.vertices()) {
      const Vec3d p = at(v);
      moved[v.idx()] = p;
      if (!movable(v)) continue;
      Vec3d normal, centroid;
      for (const FaceHandle f : mesh_.vf_range(v)) {
        Vec3d corner[3];
        int k = 0;
        for (const VertexHandle w : mesh_.fv_range(f)) corner[k++] = at(w);
        normal = normal + triangleNormal(corner[0], corner[1], corner[2]);
      }
      double weightSum = 0;
      for (const VertexHandle w : mesh_.vv_range(v)) {
        // Neighbours in finer regions pull harder, which keeps the grading rather than averaging it out.
        const double size = options_.targetEdgeLength(at(w));
        const double weight = 1.0 / (size * size);
        centroid = centroid + at(w) * weight;
        weightSum += weight;
      }
      if (weightSum <= 0 || length(normal) <= 0) continue;
      centroid = centroid * (1.0 / weightSum);
      const Vec3d n = normalized(normal);
      const Vec3d tangential = centroid + n * dot(n, p - centroid);
      moved[v.idx()] = options_.project(tangential);
    }
    for (const VertexHandle v : mesh_.vertices()) mesh_.set_point(v, toPoint(moved[v.idx()]));
  }

  RemeshOptions options_;
  Surface mesh_;
  OpenMesh::VPropHandleT<int32_t> source_;
};

}  // namespace

RemeshedSurface remeshIsotropically(const std::vector<Vec3d>& positions,
                                    const std::vector<Triangle>& triangles, const std::vector<bool>& locked,
                                    const RemeshOptions& options) {
  if (locked.size() != positions.size()) {
    throw std::invalid_argument("remeshIsotropically: " + std::to_string(locked.size()) +
                                " locked flags for " + std::to_string(positions.size()) + " vertices");
  }
  if (!options.project || !options.targetEdgeLength) {
    throw std::invalid_argument("remeshIsotropically: needs a projection and a target edge length");
  }
  Remesher remesher(positions, triangles, locked, options);
  remesher.run();
  return remesher.result();
}

}  // namespace n3dmm
