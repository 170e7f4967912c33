#pragma once
// Latent walks to bake into a glTF animation (gltf_export.h): straight interpolation between two codes,
// or a sweep of one slider (a latent axis or a principal direction of the training codes' Gaussian),
// decoded by the network in one batch.
#include <string>
#include <vector>

#include "model/io/gltf_export.h"
#include "model/inference/latent_space.h"
#include "model/inference/morphable_model.h"

namespace n3dmm {

// The two slider bases the explorer offers (LatentGaussian::codeFromAxisSigmas / ...PrincipalSigmas).
enum class SweepBasis { Axes, Principal };

// steps codes from `from` to `to`, both included: code k = interpolateCodes(from, to, k / (steps - 1)).
// Throws std::runtime_error for steps < 2 or codes of different sizes.
std::vector<std::vector<float>> interpolationWalkCodes(const std::vector<float>& from, const std::vector<float>& to,
                                                       int steps);

// steps codes that move slider `dimension` of `basis` from lowSigma to highSigma (both included), every
// other slider staying where it is in `centre` (empty: the Gaussian's mean). Throws std::runtime_error
// for steps < 2, a dimension outside [0, d), non-finite or equal bounds, or a centre of the wrong size.
std::vector<std::vector<float>> sweepWalkCodes(const LatentGaussian& gaussian, SweepBasis basis, int dimension,
                                               float lowSigma, float highSigma, int steps,
                                               const std::vector<float>& centre = {});

// Decodes the codes (one batch) into a walk in the model's topology; frameNames gives one name per code
// (empty: "frame 0", "frame 1", ...). Throws std::runtime_error when a code has the wrong size.
MorphWalk decodeWalk(MorphableModel& model, const std::vector<std::vector<float>>& codes,
                     std::vector<std::string> frameNames = {});

}  // namespace n3dmm
