#include "model/nn/mesh_operators.h"

#include <stdexcept>
#include <string>

#include "model/geometry/hierarchy_spirals.h"

namespace n3dmm {
namespace {

std::string levelName(size_t level) {
  return "mesh operators: level " + std::to_string(level);
}

torch::Tensor spiralTensor(const SpiralSet& spiral, size_t level, int64_t vertexCount) {
  if (static_cast<int64_t>(spiral.vertexCount) != vertexCount) {
    throw std::runtime_error(levelName(level) + ": spirals: expected " + std::to_string(vertexCount) +
                             " vertices, got " + std::to_string(spiral.vertexCount));
  }
  const size_t expected = spiral.vertexCount * static_cast<size_t>(spiral.length);
  if (spiral.length < 1 || spiral.indices.size() != expected) {
    throw std::runtime_error(levelName(level) + ": spirals: expected " + std::to_string(expected) +
                             " indices of length " + std::to_string(spiral.length) + ", got " +
                             std::to_string(spiral.indices.size()));
  }
  torch::Tensor indices = torch::empty({static_cast<int64_t>(expected)}, torch::kInt64);
  int64_t* out = indices.data_ptr<int64_t>();
  for (size_t k = 0; k < expected; ++k) {
    const int32_t value = spiral.indices[k];
    if (value < 0 || value > vertexCount) {
      throw std::runtime_error(levelName(level) + ": spiral index " + std::to_string(k) + ": expected 0.." +
                               std::to_string(vertexCount) + ", got " + std::to_string(value));
    }
    out[k] = value;
  }
  return indices;
}

torch::Tensor downTensor(const std::vector<int32_t>& kept, size_t level, int64_t fineCount,
                         int64_t coarseCount) {
  if (static_cast<int64_t>(kept.size()) != coarseCount) {
    throw std::runtime_error(levelName(level) + ": kept vertices: expected " + std::to_string(coarseCount) +
                             ", got " + std::to_string(kept.size()));
  }
  torch::Tensor indices = torch::empty({coarseCount}, torch::kInt64);
  int64_t* out = indices.data_ptr<int64_t>();
  for (size_t j = 0; j < kept.size(); ++j) {
    if (kept[j] < 0 || kept[j] >= fineCount) {
      throw std::runtime_error(levelName(level) + ": kept vertex " + std::to_string(j) + ": expected 0.." +
                               std::to_string(fineCount - 1) + ", got " + std::to_string(kept[j]));
    }
    out[j] = kept[j];
  }
  return indices;
}

// Rows of U become exactly 3 (index, weight) slots; short rows repeat their first index with weight 0 so
// that the gather stays in range and the padding adds nothing, forward or backward.
void upTensors(const SparseMatrix& up, size_t level, int64_t fineCount, int64_t coarseCount,
               torch::Tensor& indices, torch::Tensor& weights) {
  if (static_cast<int64_t>(up.rows) != fineCount || static_cast<int64_t>(up.cols) != coarseCount ||
      up.rowStart.size() != up.rows + 1 || up.columns.size() != up.values.size()) {
    throw std::runtime_error(levelName(level) + ": up-sampling: expected a " + std::to_string(fineCount) +
                             " x " + std::to_string(coarseCount) + " matrix, got " + std::to_string(up.rows) +
                             " x " + std::to_string(up.cols) + " with " + std::to_string(up.rowStart.size()) +
                             " row offsets");
  }
  indices = torch::empty({fineCount, 3}, torch::kInt64);
  weights = torch::zeros({fineCount, 3}, torch::kFloat32);
  int64_t* outIndex = indices.data_ptr<int64_t>();
  float* outWeight = weights.data_ptr<float>();
  for (int64_t r = 0; r < fineCount; ++r) {
    const int32_t begin = up.rowStart[r], end = up.rowStart[r + 1];
    if (begin < 0 || end <= begin || end - begin > 3 || static_cast<size_t>(end) > up.columns.size()) {
      throw std::runtime_error(levelName(level) + ": up-sampling row " + std::to_string(r) +
                               ": expected 1..3 entries, got " + std::to_string(end - begin));
    }
    for (int32_t k = begin; k < end; ++k) {
      if (up.columns[k] < 0 || up.columns[k] >= coarseCount || !(up.values[k] >= 0.0f)) {
        throw std::runtime_error(levelName(level) + ": up-sampling row " + std::to_string(r) +
                                 ": expected a column in 0.." + std::to_string(coarseCount - 1) +
                                 " and a weight >= 0, got column " + std::to_string(up.columns[k]) +
                                 " weight " + std::to_string(up.values[k]));
      }
    }
    for (int32_t slot = 0; slot < 3; ++slot) {
      const int32_t k = begin + slot;
      outIndex[3 * r + slot] = k < end ? up.columns[k] : up.columns[begin];
      if (k < end) outWeight[3 * r + slot] = up.values[k];
    }
  }
}

}  // namespace

MeshOperators buildMeshOperators(const MeshHierarchy& hierarchy, const std::vector<SpiralSet>& spirals) {
  const size_t levels = hierarchy.levels.size();
  if (levels == 0) throw std::runtime_error("mesh operators: the hierarchy has no levels");
  if (spirals.size() != levels || hierarchy.keptVertices.size() + 1 != levels ||
      hierarchy.up.size() + 1 != levels) {
    throw std::runtime_error(
        "mesh operators: expected " + std::to_string(levels) + " spiral sets, " + std::to_string(levels - 1) +
        " kept-vertex lists and up-sampling matrices, got " + std::to_string(spirals.size()) + ", " +
        std::to_string(hierarchy.keptVertices.size()) + " and " + std::to_string(hierarchy.up.size()));
  }
  MeshOperators operators;
  for (size_t level = 0; level < levels; ++level) {
    operators.vertexCounts.push_back(static_cast<int64_t>(hierarchy.levels[level].mesh.vertexCount()));
  }
  for (size_t level = 0; level < levels; ++level) {
    operators.spirals.push_back(spiralTensor(spirals[level], level, operators.vertexCounts[level]));
    operators.spiralLengths.push_back(spirals[level].length);
    operators.laplacians.push_back(scaledLaplacian(hierarchy.levels[level].mesh));
    if (level + 1 == levels) break;
    operators.downIndices.push_back(downTensor(hierarchy.keptVertices[level], level,
                                               operators.vertexCounts[level],
                                               operators.vertexCounts[level + 1]));
    torch::Tensor indices, weights;
    upTensors(hierarchy.up[level], level, operators.vertexCounts[level], operators.vertexCounts[level + 1],
              indices, weights);
    operators.upIndices.push_back(indices);
    operators.upWeights.push_back(weights);
  }
  return operators;
}

MeshOperators buildMeshOperators(const MeshHierarchy& hierarchy, const Architecture& architecture,
                                 const std::vector<int32_t>& references) {
  if (hierarchy.levels.size() != architecture.levelCount()) {
    throw std::runtime_error("mesh operators: the architecture has " +
                             std::to_string(architecture.levelCount()) + " levels, the hierarchy " +
                             std::to_string(hierarchy.levels.size()));
  }
  HierarchySpiralOptions options;
  options.hops = architecture.hops;
  options.dilation = architecture.dilation;
  options.references = references;
  return buildMeshOperators(hierarchy, buildHierarchySpirals(hierarchy, options));
}

}  // namespace n3dmm
