#include "model/geometry/subdivision.h"

#include <algorithm>
#include <unordered_map>

namespace n3dmm {

Mesh subdivideMidpoint(const Mesh& mesh) {
  Mesh out;
  out.positions = mesh.positions;
  out.triangles.reserve(mesh.triangles.size() * 4);
  std::unordered_map<uint64_t, int32_t> midpointOfEdge;
  midpointOfEdge.reserve(mesh.triangles.size() * 2);
  auto midpoint = [&](int32_t a, int32_t b) {
    const auto low = static_cast<uint64_t>(std::min(a, b)), high = static_cast<uint64_t>(std::max(a, b));
    auto [entry, inserted] = midpointOfEdge.try_emplace((low << 32) | high, static_cast<int32_t>(out.vertexCount()));
    if (inserted) {
      for (int c = 0; c < 3; ++c) {
        out.positions.push_back(0.5f * (mesh.positions[3 * static_cast<size_t>(a) + c] +
                                        mesh.positions[3 * static_cast<size_t>(b) + c]));
      }
    }
    return entry->second;
  };
  for (const Triangle& t : mesh.triangles) {
    const int32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
    out.triangles.push_back({t[0], ab, ca});
    out.triangles.push_back({ab, t[1], bc});
    out.triangles.push_back({ca, bc, t[2]});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

}  // namespace n3dmm
