#include "model/geometry/spiral_ordering.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

namespace n3dmm {
namespace {

struct DirectedEdge {
  int32_t from;
  int32_t to;
};

// Chains the fan's directed edges (a -> b for every triangle (v, a, b) in winding order). Chains start
// where an edge has no unused predecessor (a boundary), else anywhere on a cycle; edges are taken in
// triangle order so the result is deterministic.
VertexFan chainEdges(const std::vector<DirectedEdge>& edges) {
  VertexFan fan;
  std::vector<bool> used(edges.size(), false);
  auto hasUnusedInto = [&](int32_t vertex) {
    for (size_t e = 0; e < edges.size(); ++e) {
      if (!used[e] && edges[e].to == vertex) return true;
    }
    return false;
  };
  auto unusedFrom = [&](int32_t vertex) -> int {
    for (size_t e = 0; e < edges.size(); ++e) {
      if (!used[e] && edges[e].from == vertex) return static_cast<int>(e);
    }
    return -1;
  };
  for (;;) {
    int head = -1;
    for (size_t e = 0; e < edges.size() && head < 0; ++e) {
      if (!used[e] && !hasUnusedInto(edges[e].from)) head = static_cast<int>(e);
    }
    for (size_t e = 0; e < edges.size() && head < 0; ++e) {
      if (!used[e]) head = static_cast<int>(e);
    }
    if (head < 0) break;
    NeighbourChain chain;
    chain.vertices.push_back(edges[head].from);
    for (int current = head; current >= 0;) {
      used[current] = true;
      const int32_t next = edges[current].to;
      if (next == chain.vertices.front()) {
        chain.closed = true;
        break;
      }
      chain.vertices.push_back(next);
      current = unusedFrom(next);
    }
    fan.push_back(std::move(chain));
  }
  return fan;
}

// Appends vertices to a ring, skipping visited ones and emitting a requested padding slot only between
// two appended vertices, so rings never start or end with padding.
class RingBuilder {
 public:
  RingBuilder(std::vector<int32_t>& ringOf, std::vector<int32_t>& touched, int32_t ringNumber, int32_t padding)
      : ringOf_(ringOf), touched_(touched), ringNumber_(ringNumber), padding_(padding) {}

  void append(int32_t vertex) {
    if (ringOf_[vertex] >= 0) return;
    if (padPending_) ring_.push_back(padding_);
    padPending_ = false;
    ring_.push_back(vertex);
    ringOf_[vertex] = ringNumber_;
    touched_.push_back(vertex);
  }
  void requestPadding() { padPending_ = !ring_.empty(); }
  std::vector<int32_t> take() { return std::move(ring_); }

 private:
  std::vector<int32_t>& ringOf_;
  std::vector<int32_t>& touched_;
  int32_t ringNumber_;
  int32_t padding_;
  bool padPending_ = false;
  std::vector<int32_t> ring_;
};

}  // namespace

std::vector<VertexFan> counterClockwiseFans(const Mesh& mesh) {
  std::vector<std::vector<DirectedEdge>> edgesAround(mesh.vertexCount());
  for (const Triangle& t : mesh.triangles) {
    edgesAround[t[0]].push_back({t[1], t[2]});
    edgesAround[t[1]].push_back({t[2], t[0]});
    edgesAround[t[2]].push_back({t[0], t[1]});
  }
  std::vector<VertexFan> fans(mesh.vertexCount());
  for (size_t v = 0; v < fans.size(); ++v) fans[v] = chainEdges(edgesAround[v]);
  return fans;
}

std::vector<int32_t> naturalSpiral(const std::vector<VertexFan>& fans, int32_t vertex, int32_t startNeighbour,
                                   int hops, int32_t padding) {
  // ringOf marks visited vertices with their ring; reset at the end so the scratch can be reused.
  thread_local std::vector<int32_t> ringOf;
  thread_local std::vector<int32_t> touched;
  if (ringOf.size() < fans.size()) ringOf.assign(fans.size(), -1);
  touched.clear();

  std::vector<int32_t> spiral{vertex};
  ringOf[vertex] = 0;
  touched.push_back(vertex);

  // First ring: the chain holding the start, from the start on; the part before it after a padding slot
  // (for a closed chain the rotation just wraps around); then any further chains.
  RingBuilder first(ringOf, touched, 1, padding);
  const VertexFan& fan = fans[vertex];
  size_t startChain = 0;
  size_t startPosition = 0;
  for (size_t c = 0; c < fan.size(); ++c) {
    auto found = std::find(fan[c].vertices.begin(), fan[c].vertices.end(), startNeighbour);
    if (found != fan[c].vertices.end()) {
      startChain = c;
      startPosition = static_cast<size_t>(found - fan[c].vertices.begin());
      break;
    }
  }
  if (!fan.empty()) {
    const NeighbourChain& chain = fan[startChain];
    for (size_t i = startPosition; i < chain.vertices.size(); ++i) first.append(chain.vertices[i]);
    if (!chain.closed) first.requestPadding();
    for (size_t i = 0; i < startPosition; ++i) first.append(chain.vertices[i]);
    for (size_t c = 0; c < fan.size(); ++c) {
      if (c == startChain) continue;
      first.requestPadding();
      for (int32_t w : fan[c].vertices) first.append(w);
    }
  }
  std::vector<int32_t> ring = first.take();

  for (int32_t ringNumber = 2; ringNumber <= hops && !ring.empty(); ++ringNumber) {
    spiral.insert(spiral.end(), ring.begin(), ring.end());
    RingBuilder next(ringOf, touched, ringNumber, padding);
    auto visitedBefore = [&](int32_t w) { return ringOf[w] >= 0 && ringOf[w] < ringNumber; };
    for (int32_t r : ring) {
      if (r == padding) {
        next.requestPadding();
        continue;
      }
      // Around r, counter-clockwise from its visited neighbours: its outer neighbours then come in the
      // order of the sweep around the centre.
      for (const NeighbourChain& chain : fans[r]) {
        const size_t n = chain.vertices.size();
        size_t begin = 0;
        for (size_t i = 0; i < n; ++i) {
          if (!visitedBefore(chain.vertices[i]) && visitedBefore(chain.vertices[(i + n - 1) % n])) {
            begin = i;
            break;
          }
        }
        for (size_t k = 0; k < n; ++k) next.append(chain.vertices[(begin + k) % n]);
      }
    }
    ring = next.take();
  }
  spiral.insert(spiral.end(), ring.begin(), ring.end());

  for (int32_t w : touched) ringOf[w] = -1;
  return spiral;
}

std::vector<int32_t> chooseReferences(const Mesh& mesh, const Components& components,
                                      const std::vector<int32_t>& given, bool chooseMissing) {
  const size_t vertexCount = mesh.vertexCount();
  std::vector<int32_t> references(components.count, -1);
  std::vector<bool> wasGiven(components.count, false);
  for (int32_t v : given) {
    if (v < 0 || static_cast<size_t>(v) >= vertexCount) {
      throw std::invalid_argument("reference vertex " + std::to_string(v) + " is out of range (the mesh has " +
                                  std::to_string(vertexCount) + " vertices)");
    }
    const int32_t c = components.labelOfVertex[v];
    if (references[c] >= 0) {
      throw std::invalid_argument("reference vertices " + std::to_string(references[c]) + " and " +
                                  std::to_string(v) + " lie in the same connected component: give one per component");
    }
    references[c] = v;
    wasGiven[c] = true;
  }
  for (int32_t c = 0; c < components.count; ++c) {
    if (references[c] < 0 && !given.empty() && !chooseMissing) {
      throw std::invalid_argument("reference vertices: the mesh has " + std::to_string(components.count) +
                                  " connected components, but no reference was given for the one holding vertex " +
                                  std::to_string(std::find(components.labelOfVertex.begin(),
                                                           components.labelOfVertex.end(), c) -
                                                 components.labelOfVertex.begin()));
    }
  }
  for (size_t v = 0; v < vertexCount; ++v) {
    const int32_t c = components.labelOfVertex[v];
    if (wasGiven[c]) continue;
    const int32_t best = references[c];
    if (best < 0 || mesh.positions[3 * v + 2] > mesh.positions[3 * static_cast<size_t>(best) + 2]) {
      references[c] = static_cast<int32_t>(v);
    }
  }
  return references;
}

std::vector<int32_t> spiralStarts(const Mesh& mesh, const std::vector<int32_t>& references) {
  const size_t vertexCount = mesh.vertexCount();
  std::vector<std::vector<int32_t>> neighbours(vertexCount);
  for (const Triangle& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      neighbours[t[k]].push_back(t[(k + 1) % 3]);
      neighbours[t[k]].push_back(t[(k + 2) % 3]);
    }
  }
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  auto distance = [&](int32_t a, int32_t b) {
    double sum = 0;
    for (int c = 0; c < 3; ++c) {
      const double d = static_cast<double>(mesh.positions[3 * static_cast<size_t>(a) + c]) -
                       mesh.positions[3 * static_cast<size_t>(b) + c];
      sum += d * d;
    }
    return std::sqrt(sum);
  };

  std::vector<double> best(vertexCount, std::numeric_limits<double>::infinity());
  std::vector<int32_t> previous(vertexCount, -1);
  using Entry = std::pair<double, int32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (int32_t reference : references) {
    best[reference] = 0;
    queue.push({0.0, reference});
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > best[v]) continue;
    for (int32_t w : neighbours[v]) {
      const double candidate = d + distance(v, w);
      if (candidate < best[w]) {
        best[w] = candidate;
        previous[w] = v;
        queue.push({candidate, w});
      }
    }
  }
  for (int32_t reference : references) {
    double nearest = std::numeric_limits<double>::infinity();
    for (int32_t w : neighbours[reference]) {
      const double d = distance(reference, w);
      if (d < nearest) {
        nearest = d;
        previous[reference] = w;
      }
    }
  }
  return previous;
}

namespace {

// The natural spiral with the centre kept and then every dilation-th element.
std::vector<int32_t> dilatedSpiral(const std::vector<VertexFan>& fans, int32_t vertex, int32_t start, int hops,
                                   int dilation, int32_t padding) {
  std::vector<int32_t> spiral = naturalSpiral(fans, vertex, start, hops, padding);
  if (dilation <= 1) return spiral;
  std::vector<int32_t> dilated{spiral.front()};
  for (size_t i = 1; i < spiral.size(); i += static_cast<size_t>(dilation)) dilated.push_back(spiral[i]);
  return dilated;
}

}  // namespace

SpiralSet buildSpirals(const Mesh& mesh, const SpiralOptions& options) {
  if (options.hops < 1) throw std::invalid_argument("spiral hops must be >= 1, got " + std::to_string(options.hops));
  if (options.dilation < 1) {
    throw std::invalid_argument("spiral dilation must be >= 1, got " + std::to_string(options.dilation));
  }
  if (options.length < 0) {
    throw std::invalid_argument("spiral length must be >= 1 (or 0 for automatic), got " +
                                std::to_string(options.length));
  }
  const size_t vertexCount = mesh.vertexCount();
  const auto padding = static_cast<int32_t>(vertexCount);
  const Components components = connectedComponents(vertexCount, mesh.triangles);
  SpiralSet set;
  set.vertexCount = vertexCount;
  set.references = chooseReferences(mesh, components, options.references, options.chooseMissingReferences);
  const std::vector<int32_t> starts = spiralStarts(mesh, set.references);
  const std::vector<VertexFan> fans = counterClockwiseFans(mesh);

  std::vector<std::vector<int32_t>> spirals(vertexCount);
  for (size_t v = 0; v < vertexCount; ++v) {
    spirals[v] = dilatedSpiral(fans, static_cast<int32_t>(v), starts[v], options.hops, options.dilation, padding);
  }

  double sum = 0, sumSquares = 0;
  for (const auto& spiral : spirals) {
    sum += static_cast<double>(spiral.size());
    sumSquares += static_cast<double>(spiral.size()) * static_cast<double>(spiral.size());
  }
  if (vertexCount > 0) {
    set.meanNaturalLength = sum / static_cast<double>(vertexCount);
    set.stdNaturalLength =
        std::sqrt(std::max(0.0, sumSquares / static_cast<double>(vertexCount) - set.meanNaturalLength * set.meanNaturalLength));
  }
  set.length = options.length > 0 ? options.length
                                  : std::max(1, static_cast<int>(set.meanNaturalLength + 2.0 * set.stdNaturalLength));
  const auto length = static_cast<size_t>(set.length);
  set.indices.assign(vertexCount * length, padding);
  for (size_t v = 0; v < vertexCount; ++v) {
    const auto& spiral = spirals[v];
    if (spiral.size() < length) ++set.paddedCount;
    if (spiral.size() > length) ++set.truncatedCount;
    std::copy_n(spiral.begin(), std::min(length, spiral.size()), set.indices.begin() + static_cast<std::ptrdiff_t>(v * length));
  }
  return set;
}

SpiralAlternatives buildSpiralAlternatives(const Mesh& mesh, const SpiralSet& set, int hops, int dilation) {
  const size_t vertexCount = mesh.vertexCount();
  if (set.vertexCount != vertexCount || set.length < 1 ||
      set.indices.size() != vertexCount * static_cast<size_t>(set.length)) {
    throw std::invalid_argument("spiral alternatives: the spiral set does not belong to this mesh (" +
                                std::to_string(set.vertexCount) + " vertices, mesh " + std::to_string(vertexCount) +
                                ")");
  }
  const auto padding = static_cast<int32_t>(vertexCount);
  const std::vector<int32_t> starts = spiralStarts(mesh, set.references);
  const std::vector<VertexFan> fans = counterClockwiseFans(mesh);
  std::vector<std::vector<int32_t>> startsOfVertex(vertexCount);
  SpiralAlternatives alternatives;
  alternatives.vertexCount = vertexCount;
  alternatives.length = set.length;
  alternatives.maxChoices = 1;
  for (size_t v = 0; v < vertexCount; ++v) {
    std::vector<int32_t>& candidates = startsOfVertex[v];
    candidates.push_back(starts[v]);
    // The fan from the fixed start onward, counter-clockwise, then the other chains.
    for (const NeighbourChain& chain : fans[v]) {
      const auto& ring = chain.vertices;
      const auto at = std::find(ring.begin(), ring.end(), starts[v]);
      const size_t offset = at == ring.end() ? 0 : static_cast<size_t>(at - ring.begin());
      for (size_t k = 0; k < ring.size(); ++k) {
        const int32_t candidate = ring[(offset + k) % ring.size()];
        if (candidate != starts[v]) candidates.push_back(candidate);
      }
    }
    alternatives.maxChoices = std::max(alternatives.maxChoices, static_cast<int>(candidates.size()));
  }
  const auto length = static_cast<size_t>(set.length);
  const auto choices = static_cast<size_t>(alternatives.maxChoices);
  alternatives.choiceCount.resize(vertexCount);
  alternatives.indices.assign(vertexCount * choices * length, padding);
  for (size_t v = 0; v < vertexCount; ++v) {
    const std::vector<int32_t>& candidates = startsOfVertex[v];
    alternatives.choiceCount[v] = static_cast<int32_t>(candidates.size());
    for (size_t c = 0; c < choices; ++c) {
      int32_t* target = alternatives.indices.data() + (v * choices + c) * length;
      if (c == 0) {
        std::copy_n(set.spiral(v), length, target);  // the set's own spiral, exactly
      } else if (c < candidates.size()) {
        const std::vector<int32_t> spiral =
            dilatedSpiral(fans, static_cast<int32_t>(v), candidates[c], hops, dilation, padding);
        std::copy_n(spiral.begin(), std::min(length, spiral.size()), target);
      } else {
        std::copy_n(set.spiral(v), length, target);
      }
    }
  }
  return alternatives;
}

}  // namespace n3dmm
