#pragma once
// The order a network keeps each level's vertices in: reverse Cuthill-McKee on the level's triangle edges,
// so that neighbours sit close in index. The kernels split one mesh's rows among the threads in index
// ranges; in the template's own order a thread's gathers read rows the other threads have just written.
// Measured on the default template (24% of whose edges join the two halves of its index range, against
// 2.5% renumbered): one mesh decoded on 2 threads in 1.05 ms, renumbered 0.76 ms (1 thread: 1.07 ms both).
// The network renumbers its operators once and converts at its input and output, so that meshes, codes
// and weights keep the template's order.
#include <torch/torch.h>

#include <vector>

#include "model/nn/mesh_operators.h"

namespace n3dmm {

struct LevelNumbering {
  torch::Tensor order;           // int64 [V]: the template-order index of the network's vertex i
  torch::Tensor rank;            // int64 [V]: the network's index of template-order vertex j
  torch::Tensor rankAndPadding;  // int64 [V + 1]: rank, then V (the spirals' padding index stays V)
};

struct RenumberedOperators {
  MeshOperators operators;             // the same operators on the network's numbering
  std::vector<LevelNumbering> levels;  // per level
};

// Deterministic: the same operators give the same numbering on every run and every rank.
RenumberedOperators renumberForLocality(const MeshOperators& operators);

// Per-sample spirals of a level ([B, V * L], template order, as the ordering ablation draws them) on the
// network's numbering.
torch::Tensor renumberedSpirals(const torch::Tensor& spirals, const LevelNumbering& level);
// The same for every level's (none: none).
std::vector<torch::Tensor> renumberedSampleSpirals(const std::vector<torch::Tensor>& spirals,
                                                   const std::vector<LevelNumbering>& levels);

}  // namespace n3dmm
