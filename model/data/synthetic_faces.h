#pragma once
// The default dataset: a procedural, licence-clean face model on one fixed template (face surface plus
// two eyeballs, millimetres), with smooth local identity factors and strongly non-linear expressions.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "model/core/random.h"
#include "model/data/dataset.h"
#include "model/geometry/mesh.h"

namespace n3dmm {

class SyntheticFaceModel {
 public:
  SyntheticFaceModel();  // builds the template once; deterministic

  const Mesh& templateMesh() const { return template_; }
  const std::vector<std::string>& parameterNames() const { return parameterNames_; }

  // Draws one parameter vector (identity and expression) from the model's prior.
  std::vector<float> sampleParameters(Random& random) const;

  // Writes the deformed template's positions for the parameters (vertexCount() * 3 floats).
  void generate(const float* parameters, float* positions) const;

 private:
  Mesh template_;
  std::vector<std::string> parameterNames_;
  // further private state as the implementation needs
};

struct SyntheticDatasetOptions {
  size_t trainCount = 4000;
  size_t testCount = 1000;
  uint64_t seed = 1;
};

// Generates train and test sets (parameters recorded as attributes, labels "train/i", "test/i").
Dataset generateSyntheticDataset(const SyntheticDatasetOptions& options);

}  // namespace n3dmm
