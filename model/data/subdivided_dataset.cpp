#include "model/data/subdivided_dataset.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "model/geometry/subdivision.h"

namespace n3dmm {
namespace {

MeshSet subdividedSet(const MeshSet& set, const Mesh& templateMesh, int times, size_t fineVertexCount) {
  MeshSet fine = set;
  fine.positions.clear();
  fine.positions.reserve(set.count * fineVertexCount * 3);
  const size_t coarseValues = templateMesh.vertexCount() * 3;
  for (size_t i = 0; i < set.count; ++i) {
    Mesh mesh = templateMesh;
    mesh.positions.assign(set.positions.begin() + static_cast<std::ptrdiff_t>(i * coarseValues),
                          set.positions.begin() + static_cast<std::ptrdiff_t>((i + 1) * coarseValues));
    for (int k = 0; k < times; ++k) mesh = subdivideMidpoint(mesh);
    fine.positions.insert(fine.positions.end(), mesh.positions.begin(), mesh.positions.end());
  }
  return fine;
}

}  // namespace

Dataset subdividedDataset(const Dataset& dataset, int times) {
  if (times < 0) throw std::invalid_argument("subdivided dataset: times must be >= 0, got " + std::to_string(times));
  Dataset fine = dataset;
  for (int k = 0; k < times; ++k) fine.templateMesh = subdivideMidpoint(fine.templateMesh);
  const size_t fineVertexCount = fine.templateMesh.vertexCount();
  for (auto [from, to] : {std::pair<const MeshSet*, MeshSet*>{&dataset.train, &fine.train},
                          {&dataset.validation, &fine.validation},
                          {&dataset.test, &fine.test}}) {
    *to = subdividedSet(*from, dataset.templateMesh, times, fineVertexCount);
  }
  if (times > 0) fine.description += ", midpoint-subdivided " + std::to_string(times) + "x";
  return fine;
}

}  // namespace n3dmm
