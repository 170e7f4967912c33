#pragma once
// High-resolution copies of a dataset, for benchmarks at 25K, 100K, ... vertices.
#include "model/data/dataset.h"

namespace n3dmm {

// Midpoint-subdivides the template and every mesh of every split `times` times (4x the triangles each).
// The new vertices depend on the topology alone, so the meshes stay in correspondence with the new
// template: each new vertex is its edge's midpoint in that mesh. Labels and attributes are kept.
Dataset subdividedDataset(const Dataset& dataset, int times);

}  // namespace n3dmm
