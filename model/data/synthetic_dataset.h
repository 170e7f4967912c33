#pragma once
// The default dataset, shaped like COMA: subjects x COMA's twelve expression sequences (neutral -> apex ->
// neutral) on the synthetic heads, split by one of the Neural 3D Morphable Models paper's two protocols:
//   interpolation: every 10th frame of every sequence (frames 9, 19, ...) is a test mesh, the rest train;
//   extrapolation: one expression kind, held out, is the test set; the other eleven train.
// Meshes are labelled like COMA's files, "subject03/high_smile/frame017". Each mesh records its named
// identity factors, its expression actions and the kind's intensity as attributes. Deterministic by seed;
// subject k's face and sequences do not depend on the number of subjects, the frame count or the protocol.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "model/data/dataset.h"

namespace n3dmm {

class SyntheticHeadModel;

enum class SyntheticProtocol { Interpolation, Extrapolation };

// "interpolation" or "extrapolation"; the parser throws std::invalid_argument for anything else.
std::string protocolName(SyntheticProtocol protocol);
SyntheticProtocol protocolFromName(const std::string& name);

struct SyntheticDatasetOptions {
  size_t subjects = 16;
  size_t framesPerSequence = 30;
  SyntheticProtocol protocol = SyntheticProtocol::Interpolation;
  std::string heldOutExpression = "high_smile";  // extrapolation's test expression (a COMA kind)
  std::vector<std::string> expressions;          // the kinds performed, in COMA's order; empty: all twelve
  uint64_t seed = 1;

  SyntheticDatasetOptions& withSubjects(size_t value) {
    subjects = value;
    return *this;
  }
  SyntheticDatasetOptions& withFrames(size_t value) {
    framesPerSequence = value;
    return *this;
  }
  SyntheticDatasetOptions& withProtocol(SyntheticProtocol value) {
    protocol = value;
    return *this;
  }
  SyntheticDatasetOptions& withHeldOut(std::string value) {
    heldOutExpression = std::move(value);
    return *this;
  }
  SyntheticDatasetOptions& withExpressions(std::vector<std::string> value) {
    expressions = std::move(value);
    return *this;
  }
  SyntheticDatasetOptions& withSeed(uint64_t value) {
    seed = value;
    return *this;
  }

  // Throws std::invalid_argument naming the field: at least 1 subject, 10 .. 1000 frames (so that the
  // interpolation protocol tests something), known expressions without repeats, a held-out expression
  // among them and another to train on for the extrapolation protocol, at most 8 GiB of positions.
  void validate() const;
  std::vector<size_t> kinds() const;  // the expression kinds' indices, ascending
  size_t meshCount() const;           // subjects * kinds * framesPerSequence
};

// Every 10th frame of a sequence (frame % 10 == 9) is an interpolation test frame.
constexpr size_t kInterpolationTestEvery = 10;

// "subject03/high_smile/frame017" (subjects counted from 1, frames from 0).
std::string syntheticMeshLabel(size_t subject, size_t kind, size_t frame);

// Generates the meshes and splits them by the options' protocol. Throws std::invalid_argument as validate().
Dataset generateSyntheticDataset(const SyntheticDatasetOptions& options);
// The same on a model built once, for callers that generate several datasets (both protocols).
Dataset generateSyntheticDataset(const SyntheticHeadModel& model, const SyntheticDatasetOptions& options);

}  // namespace n3dmm
