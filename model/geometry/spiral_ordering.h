#pragma once
// The spiral patch operator's vertex orderings (Neural 3D Morphable Models, section 3.1).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "model/geometry/mesh.h"

namespace n3dmm {

struct SpiralOptions {
  int hops = 1;                     // rings around each vertex
  int dilation = 1;                 // keep the centre, then every dilation-th element of the spiral
  int length = 0;                   // fixed length L; 0 chooses floor(mean + 2 std) of the natural lengths
  std::vector<int32_t> references;  // reference vertices, at most one per connected component
  bool chooseMissingReferences = false;  // choose for components without one instead of refusing
};

struct SpiralSet {
  size_t vertexCount = 0;
  int length = 0;                   // L: columns of indices
  std::vector<int32_t> indices;     // vertexCount * length; value vertexCount is the dummy zero vertex
  std::vector<int32_t> references;  // the reference vertex used for each component
  double meanNaturalLength = 0;     // before padding or truncation
  double stdNaturalLength = 0;
  size_t paddedCount = 0;           // spirals shorter than L (padded with the dummy vertex)
  size_t truncatedCount = 0;        // spirals longer than L

  int32_t paddingIndex() const { return static_cast<int32_t>(vertexCount); }
  const int32_t* spiral(size_t vertex) const { return indices.data() + vertex * static_cast<size_t>(length); }
};

// A vertex's neighbours in counter-clockwise order (with respect to the triangle winding), as chains:
// an interior manifold vertex has one closed chain, a boundary vertex one open chain from one boundary
// neighbour to the other, a non-manifold vertex several.
struct NeighbourChain {
  std::vector<int32_t> vertices;
  bool closed = false;
};
using VertexFan = std::vector<NeighbourChain>;
std::vector<VertexFan> counterClockwiseFans(const Mesh& mesh);

// The vertex's natural spiral: the vertex, then its 1-ring, 2-ring, ... up to hops rings. The 1-ring is
// the fan walked counter-clockwise from startNeighbour (-1: from the fan's first vertex); at an open
// boundary it continues from the start's other side after one padding slot (the value padding), as the
// reference code does, and further non-manifold chains follow, each after a padding slot. Each outer ring
// sweeps the previous ring in order, taking every vertex's unvisited neighbours counter-clockwise from
// its visited ones, and carries the previous ring's padding slots outward.
std::vector<int32_t> naturalSpiral(const std::vector<VertexFan>& fans, int32_t vertex, int32_t startNeighbour,
                                   int hops, int32_t padding);

// The first spiral element of every vertex: its neighbour on the shortest edge-length path to its
// component's reference vertex; the reference's nearest neighbour for the reference; -1 when isolated.
std::vector<int32_t> spiralStarts(const Mesh& mesh, const std::vector<int32_t>& references);

// For each component (in component order), its reference vertex. Given vertices may come in any order,
// at most one per component; a component without one is an error unless chooseMissing (or nothing was
// given), in which case its vertex with the largest z is taken (the nose tip of a face looking along +z),
// lowest index on ties.
std::vector<int32_t> chooseReferences(const Mesh& mesh, const Components& components,
                                      const std::vector<int32_t>& given, bool chooseMissing);

// All spirals of a mesh, padded with the dummy vertex or truncated to a common length.
SpiralSet buildSpirals(const Mesh& mesh, const SpiralOptions& options);

// Every vertex's spiral for each possible start in its first ring, for the ordering ablations of Lim et
// al. (the paper's table 2): the same rings walked the same way round, only the 1-ring's first vertex
// differs. Choice 0 is the set's own spiral; the rest follow the fan counter-clockwise. Length, padding
// and dilation are the set's (the options it was built with).
struct SpiralAlternatives {
  size_t vertexCount = 0;
  int length = 0;
  int maxChoices = 0;
  std::vector<int32_t> choiceCount;  // per vertex, at least 1
  std::vector<int32_t> indices;      // vertexCount * maxChoices * length; unused choices repeat choice 0

  const int32_t* spiral(size_t vertex, int choice) const {
    return indices.data() + (vertex * static_cast<size_t>(maxChoices) + static_cast<size_t>(choice)) *
                                static_cast<size_t>(length);
  }
};
SpiralAlternatives buildSpiralAlternatives(const Mesh& mesh, const SpiralSet& set, int hops, int dilation);

}  // namespace n3dmm
