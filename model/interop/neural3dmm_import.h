#pragma once
// Models trained by the reference PyTorch code (gbouritsas/Neural3DMM) as n3dmm model files. Python
// (tools/neural3dmm/neural3dmm_reader.py, on Debian's python3-torch) unpickles the results folder and
// recomputes the reference's spirals into plain arrays; this builds the checkpoint from those arrays.
#include <filesystem>
#include <string>

#include "model/format/checkpoint.h"

namespace n3dmm {

// Reads manifest.json and the .npy arrays of the reader's output folder. The reference's dummy vertex
// becomes each level's padding index; its encoder's weights on the always-zero coarsest dummy are
// dropped; its decoder keeps writing the coarsest dummy (Architecture::decoderDummyVertex), which its
// first convolution reads in the padding slots. No training data here: the latent statistics are the
// standard normal and there is no PCA baseline (addTrainingDataStatistics adds them from a dataset). Throws std::runtime_error naming the array and the
// mismatch for anything the n3dmm skeleton cannot hold exactly (extra convolutions, D rows that are not
// selections, U rows with more than 3 weights, weights of unexpected shape).
Checkpoint checkpointFromNeural3dmmArrays(const std::filesystem::path& directory, const std::string& units);

}  // namespace n3dmm
