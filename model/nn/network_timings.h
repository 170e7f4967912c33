#pragma once
// The speed figures of a spiral autoencoder: decoding (interactive use) and training steps.
#include <cstdint>

#include "model/nn/spiral_autoencoder.h"

namespace n3dmm {

struct NetworkTimings {
  double decodeOneMs = 0;           // one code -> one mesh, one thread, inference mode
  double decodeOneThreadedMs = 0;   // the same on `threads` threads (the explorer's decode)
  double decodeBatchMsPerMesh = 0;  // a batch of codes on `threads` threads, per mesh
  double trainStepMs = 0;           // forward, L1 loss, backward, Adam step on a batch, on `threads` threads
  int threads = 0;
};

struct NetworkTimingOptions {
  int threads = 2;  // for the batch decode and the training step
  int64_t batchSize = 16;
  double secondsPerFigure = 0.5;  // measuring time per figure, after warm-up (at least 5 repetitions)
};

// Medians over repeated runs on random normalised inputs. Restores torch's thread count and the
// network's weights afterwards (the training steps run on them with a throw-away Adam optimiser).
NetworkTimings measureNetworkTimings(SpiralAutoencoder& network, const NetworkTimingOptions& options = {});

}  // namespace n3dmm
