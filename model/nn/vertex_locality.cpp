#include "model/nn/vertex_locality.h"

#include <algorithm>
#include <cstdint>
#include <numeric>

namespace n3dmm {
namespace {

// Reverse Cuthill-McKee over the Laplacian's pattern (the triangle edges): breadth first from the
// lowest-degree unvisited vertex of each component, neighbours by rising degree, ties by index.
std::vector<int64_t> reverseCuthillMcKee(const ScaledLaplacian& laplacian) {
  const int64_t count = laplacian.vertexCount;
  const int64_t* rowStart = laplacian.rowStart.data_ptr<int64_t>();
  const int64_t* columns = laplacian.columns.data_ptr<int64_t>();
  const auto degree = [&](int64_t v) { return rowStart[v + 1] - rowStart[v]; };
  const auto lowerDegree = [&](int64_t a, int64_t b) {
    return std::make_pair(degree(a), a) < std::make_pair(degree(b), b);
  };
  std::vector<int64_t> starts(static_cast<size_t>(count));
  std::iota(starts.begin(), starts.end(), 0);
  std::sort(starts.begin(), starts.end(), lowerDegree);
  std::vector<char> visited(static_cast<size_t>(count), 0);
  std::vector<int64_t> order;
  order.reserve(static_cast<size_t>(count));
  std::vector<int64_t> neighbours;
  for (const int64_t start : starts) {
    if (visited[static_cast<size_t>(start)]) continue;
    visited[static_cast<size_t>(start)] = 1;
    order.push_back(start);
    for (size_t head = order.size() - 1; head < order.size(); ++head) {
      const int64_t v = order[head];
      neighbours.assign(columns + rowStart[v], columns + rowStart[v + 1]);
      std::sort(neighbours.begin(), neighbours.end(), lowerDegree);
      for (const int64_t w : neighbours) {
        if (w == v || visited[static_cast<size_t>(w)]) continue;
        visited[static_cast<size_t>(w)] = 1;
        order.push_back(w);
      }
    }
  }
  std::reverse(order.begin(), order.end());
  return order;
}

LevelNumbering numberingOf(const ScaledLaplacian& laplacian) {
  const std::vector<int64_t> order = reverseCuthillMcKee(laplacian);
  const auto count = static_cast<int64_t>(order.size());
  LevelNumbering numbering;
  numbering.order = torch::tensor(order, torch::kInt64);
  numbering.rankAndPadding = torch::empty({count + 1}, torch::kInt64);
  int64_t* rank = numbering.rankAndPadding.data_ptr<int64_t>();
  for (int64_t i = 0; i < count; ++i) rank[order[static_cast<size_t>(i)]] = i;
  rank[count] = count;
  numbering.rank = numbering.rankAndPadding.narrow(0, 0, count);
  return numbering;
}

// The rows in the network's order, each row's entries (and their order) kept, columns renumbered.
ScaledLaplacian renumberedLaplacian(const ScaledLaplacian& laplacian, const LevelNumbering& level) {
  const int64_t count = laplacian.vertexCount;
  const int64_t* rowStart = laplacian.rowStart.data_ptr<int64_t>();
  const int64_t* columns = laplacian.columns.data_ptr<int64_t>();
  const float* values = laplacian.values.data_ptr<float>();
  const int64_t* order = level.order.data_ptr<int64_t>();
  const int64_t* rank = level.rank.data_ptr<int64_t>();
  ScaledLaplacian result;
  result.vertexCount = count;
  result.rowStart = torch::empty({count + 1}, torch::kInt64);
  result.columns = torch::empty_like(laplacian.columns);
  result.values = torch::empty_like(laplacian.values);
  int64_t* newStart = result.rowStart.data_ptr<int64_t>();
  int64_t* newColumns = result.columns.data_ptr<int64_t>();
  float* newValues = result.values.data_ptr<float>();
  newStart[0] = 0;
  for (int64_t i = 0; i < count; ++i) {
    int64_t next = newStart[i];
    for (int64_t e = rowStart[order[i]]; e < rowStart[order[i] + 1]; ++e, ++next) {
      newColumns[next] = rank[columns[e]];
      newValues[next] = values[e];
    }
    newStart[i + 1] = next;
  }
  return result;
}

}  // namespace

RenumberedOperators renumberForLocality(const MeshOperators& operators) {
  RenumberedOperators result;
  result.operators = operators;
  MeshOperators& renumbered = result.operators;
  const size_t levels = operators.levelCount();
  for (size_t level = 0; level < levels; ++level) {
    result.levels.push_back(numberingOf(operators.laplacians.at(level)));
  }
  for (size_t level = 0; level < levels; ++level) {
    const LevelNumbering& here = result.levels[level];
    renumbered.spirals[level] = renumberedSpirals(operators.spirals[level].view({1, -1}), here).view({-1});
    renumbered.laplacians[level] = renumberedLaplacian(operators.laplacians[level], here);
    if (level + 1 == levels) continue;
    const LevelNumbering& coarser = result.levels[level + 1];
    // Down: each kept vertex (coarser numbering) names its vertex of this level; up: each vertex of this
    // level names three of the coarser level, with their weights.
    renumbered.downIndices[level] =
        here.rank.index_select(0, operators.downIndices[level].index_select(0, coarser.order));
    renumbered.upIndices[level] =
        coarser.rank.index_select(0, operators.upIndices[level].index_select(0, here.order).reshape({-1}))
            .view({-1, 3});
    renumbered.upWeights[level] = operators.upWeights[level].index_select(0, here.order);
  }
  return result;
}

std::vector<torch::Tensor> renumberedSampleSpirals(const std::vector<torch::Tensor>& spirals,
                                                   const std::vector<LevelNumbering>& levels) {
  std::vector<torch::Tensor> result;
  for (size_t level = 0; level < spirals.size(); ++level) {
    result.push_back(renumberedSpirals(spirals[level], levels.at(level)));
  }
  return result;
}

torch::Tensor renumberedSpirals(const torch::Tensor& spirals, const LevelNumbering& level) {
  const int64_t samples = spirals.size(0), vertices = level.order.size(0), length = spirals.size(1) / vertices;
  const torch::Tensor rows = spirals.view({samples, vertices, length}).index_select(1, level.order);
  return level.rankAndPadding.index_select(0, rows.reshape({-1})).view({samples, vertices * length});
}

}  // namespace n3dmm
