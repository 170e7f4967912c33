#include "model/geometry/mesh_hierarchy.h"

#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "model/geometry/closest_triangle.h"
#include "model/geometry/quadric_decimation.h"

namespace n3dmm {
namespace {

void validateTriangles(const Mesh& mesh) {
  const auto vertexCount = static_cast<int64_t>(mesh.vertexCount());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tri = mesh.triangles[t];
    for (int32_t v : tri) {
      if (v < 0 || v >= vertexCount) {
        throw std::invalid_argument("template triangle " + std::to_string(t) + " references vertex " +
                                    std::to_string(v) + ", but the template has " + std::to_string(vertexCount) +
                                    " vertices");
      }
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
      throw std::invalid_argument("template triangle " + std::to_string(t) + " repeats a vertex (" +
                                  std::to_string(tri[0]) + ", " + std::to_string(tri[1]) + ", " +
                                  std::to_string(tri[2]) + ")");
    }
  }
}

std::array<float, 3> positionOf(const Mesh& mesh, size_t v) {
  return {mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]};
}

// U: kept vertices copy their coarse twin exactly; the others take barycentric weights on the nearest
// coarse triangle of their own component (never another part's: an eyelid must not follow an eyeball).
SparseMatrix upsamplingMatrix(const HierarchyLevel& fine, const HierarchyLevel& coarse,
                              const std::vector<int32_t>& kept, int32_t componentCount) {
  const size_t fineCount = fine.mesh.vertexCount();
  std::vector<int32_t> coarseIndexOfFine(fineCount, -1);
  for (size_t j = 0; j < kept.size(); ++j) coarseIndexOfFine[kept[j]] = static_cast<int32_t>(j);

  std::vector<std::vector<Triangle>> trianglesOfComponent(componentCount);
  for (const Triangle& t : coarse.mesh.triangles) trianglesOfComponent[coarse.componentOfVertex[t[0]]].push_back(t);
  std::vector<std::vector<int32_t>> verticesOfComponent(componentCount);
  for (size_t j = 0; j < coarse.mesh.vertexCount(); ++j) {
    verticesOfComponent[coarse.componentOfVertex[j]].push_back(static_cast<int32_t>(j));
  }
  std::vector<std::unique_ptr<ClosestTriangleTree>> trees(componentCount);
  for (int32_t c = 0; c < componentCount; ++c) {
    if (!trianglesOfComponent[c].empty()) {
      trees[c] = std::make_unique<ClosestTriangleTree>(coarse.mesh.positions.data(), coarse.mesh.vertexCount(),
                                                       trianglesOfComponent[c]);
    }
  }

  SparseMatrix u;
  u.rows = fineCount;
  u.cols = coarse.mesh.vertexCount();
  u.rowStart.reserve(fineCount + 1);
  u.rowStart.push_back(0);
  for (size_t i = 0; i < fineCount; ++i) {
    const int32_t label = fine.componentOfVertex[i];
    const std::array<float, 3> point = positionOf(fine.mesh, i);
    if (coarseIndexOfFine[i] >= 0) {
      u.columns.push_back(coarseIndexOfFine[i]);
      u.values.push_back(1.0f);
    } else if (trees[label]) {
      const ClosestPoint nearest = trees[label]->closest(point);
      const Triangle& tri = trianglesOfComponent[label][nearest.triangle];
      for (int k = 0; k < 3; ++k) {
        if (nearest.barycentric[k] > 0.0f) {
          u.columns.push_back(tri[k]);
          u.values.push_back(nearest.barycentric[k]);
        }
      }
    } else {
      // A component reduced to isolated vertices: follow its nearest one.
      int32_t best = -1;
      float bestDistance = std::numeric_limits<float>::infinity();
      for (int32_t j : verticesOfComponent[label]) {
        const std::array<float, 3> q = positionOf(coarse.mesh, j);
        const float distance = (q[0] - point[0]) * (q[0] - point[0]) + (q[1] - point[1]) * (q[1] - point[1]) +
                               (q[2] - point[2]) * (q[2] - point[2]);
        if (distance < bestDistance) {
          bestDistance = distance;
          best = j;
        }
      }
      u.columns.push_back(best);
      u.values.push_back(1.0f);
    }
    u.rowStart.push_back(static_cast<int32_t>(u.columns.size()));
  }
  return u;
}

}  // namespace

SparseMatrix selectionMatrix(const std::vector<int32_t>& kept, size_t fineCount) {
  SparseMatrix d;
  d.rows = kept.size();
  d.cols = fineCount;
  d.rowStart.resize(kept.size() + 1);
  for (size_t r = 0; r < kept.size(); ++r) {
    d.rowStart[r] = static_cast<int32_t>(r);
    d.columns.push_back(kept[r]);
    d.values.push_back(1.0f);
  }
  d.rowStart[kept.size()] = static_cast<int32_t>(kept.size());
  return d;
}

MeshHierarchy buildMeshHierarchy(const Mesh& templateMesh, const std::vector<int>& factors) {
  validateTriangles(templateMesh);
  for (int factor : factors) {
    if (factor < 1) throw std::invalid_argument("hierarchy factors must be >= 1, got " + std::to_string(factor));
  }
  MeshHierarchy hierarchy;
  const Components components = connectedComponents(templateMesh.vertexCount(), templateMesh.triangles);
  hierarchy.componentCount = components.count;
  hierarchy.levels.push_back({templateMesh, components.labelOfVertex});

  for (int factor : factors) {
    const HierarchyLevel& fine = hierarchy.levels.back();
    DecimationResult decimated = decimateByQuadricError(fine.mesh, fine.componentOfVertex, factor);
    HierarchyLevel coarse;
    coarse.mesh.triangles = std::move(decimated.triangles);
    coarse.mesh.positions.reserve(decimated.keptVertices.size() * 3);
    coarse.componentOfVertex.reserve(decimated.keptVertices.size());
    for (int32_t v : decimated.keptVertices) {
      for (int c = 0; c < 3; ++c) coarse.mesh.positions.push_back(fine.mesh.positions[3 * static_cast<size_t>(v) + c]);
      coarse.componentOfVertex.push_back(fine.componentOfVertex[v]);
    }
    hierarchy.down.push_back(selectionMatrix(decimated.keptVertices, fine.mesh.vertexCount()));
    hierarchy.up.push_back(upsamplingMatrix(fine, coarse, decimated.keptVertices, hierarchy.componentCount));
    hierarchy.keptVertices.push_back(std::move(decimated.keptVertices));
    hierarchy.levels.push_back(std::move(coarse));
  }
  return hierarchy;
}

std::vector<Triangle> surfaceAtLevel(const MeshHierarchy& hierarchy, size_t level) {
  if (level >= hierarchy.levels.size()) {
    throw std::out_of_range("surfaceAtLevel: level " + std::to_string(level) + " of a hierarchy of " +
                            std::to_string(hierarchy.levels.size()) + " levels");
  }
  std::vector<Triangle> triangles = hierarchy.levels[level].mesh.triangles;
  // Walk the kept-vertex maps from the level down to the template.
  for (size_t finer = level; finer-- > 0;) {
    const std::vector<int32_t>& kept = hierarchy.keptVertices[finer];
    for (Triangle& triangle : triangles) {
      for (int32_t& vertex : triangle) vertex = kept[static_cast<size_t>(vertex)];
    }
  }
  return triangles;
}

std::vector<Triangle> lighterSurface(const MeshHierarchy& hierarchy, size_t maxTriangles) {
  if (hierarchy.levels.empty() || hierarchy.levels[0].mesh.triangles.size() <= maxTriangles) return {};
  for (size_t level = 1; level < hierarchy.levels.size(); ++level) {
    if (hierarchy.levels[level].mesh.triangles.size() <= maxTriangles) return surfaceAtLevel(hierarchy, level);
  }
  return {};
}

}  // namespace n3dmm
