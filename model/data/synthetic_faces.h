#pragma once
// The default dataset: a procedural, licence-clean face model on one fixed template (face surface plus
// two eyeballs, millimetres), with smooth local identity factors and strongly non-linear expressions.
//
// Coordinates: millimetres, y up, the face looks along +z, +x is the subject's left, origin near the head
// centre. The face surface (component 0) is a mask from the forehead to under the chin and from ear to ear,
// with two eye openings and a mouth slit (open boundaries); the eyeballs (components 1 and 2, left then
// right) sit in the openings behind the lids.
//
// Parameters, in this order and in natural units (see parameterNames()):
//   identity, millimetres, each a smooth displacement field with compact falloff (prior: normal,
//   truncated at 2.5 sigma): face width, face height, jaw width, chin length, chin protrusion, nose length,
//   nose width, nose bridge, nose tip, brow protrusion, cheek fullness, eye spacing, lip thickness,
//   forehead slope;
//   expression: jaw opening (degrees, rotation of the lower face about a hinge near the ears, blended into
//   the cheeks), blink left / right (0 open .. 1 closed; the lids rotate about the eye's horizontal axis),
//   smile left / right (-1 .. 1; the mouth corners travel along arcs, up and back or down), pucker (0 .. 1;
//   the corners swing forward and inward), brow raise (-1 .. 1), gaze yaw and pitch (degrees; the eyeballs
//   rotate about their centres).
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "model/core/random.h"
#include "model/data/dataset.h"
#include "model/data/face_template.h"
#include "model/geometry/mesh.h"

namespace n3dmm {

class SyntheticFaceModel {
 public:
  SyntheticFaceModel();  // builds the template and the deformation fields once; deterministic

  const Mesh& templateMesh() const { return face_.mesh; }
  // The template with its landmarks (lid rims, lip lines, eye centres, jaw hinge, chin, forehead, nose tip).
  const FaceTemplate& faceTemplate() const { return face_; }
  const std::vector<std::string>& parameterNames() const { return parameterNames_; }
  size_t parameterCount() const { return parameterNames_.size(); }
  // Index of a named parameter; throws std::runtime_error naming the unknown parameter.
  size_t parameterIndex(const std::string& name) const;
  // The prior's support for parameter `index`: [-2.5 sigma, 2.5 sigma] for identity, the range for
  // expressions.
  std::pair<float, float> parameterRange(size_t index) const;
  // All zeros: generate() then gives the template exactly.
  std::vector<float> neutralParameters() const { return std::vector<float>(parameterCount(), 0.0f); }

  // Draws one parameter vector (identity and expression) from the model's prior.
  std::vector<float> sampleParameters(Random& random) const;

  // Writes the deformed template's positions for the parameters (parameterCount() floats) into positions
  // (vertexCount() * 3 floats).
  void generate(const float* parameters, float* positions) const;

  // Where an eye's centre (eye 0 left, 1 right) is for the parameters: identity moves the eyes, expressions
  // rotate the eyeballs and lids about it.
  Vec3d eyeCentre(const float* parameters, int eye) const;

  // A sparse set of vertices with one weight each (the share of a deformation each vertex follows).
  struct WeightedVertices {
    std::vector<int32_t> vertices;
    std::vector<float> weights;
  };

 private:
  // A point the expressions turn about, carried along by the identity fields.
  struct Anchor {
    Vec3d point;
    std::vector<Vec3d> displacement;  // per identity factor, per unit of the factor
  };
  Vec3d anchorPosition(const Anchor& anchor, const float* parameters) const;

  FaceTemplate face_;
  std::vector<std::string> parameterNames_;
  std::vector<std::vector<float>> identityFields_;  // per identity factor: vertexCount() * 3 floats
  Anchor jawHinge_;
  std::array<Anchor, 2> eyes_;
  std::array<Anchor, 2> mouthCorners_;  // left (+x), right
  Anchor mouthCentre_;
  WeightedVertices jaw_;
  std::array<WeightedVertices, 2> upperLids_, lowerLids_;  // weight: closing angle (radians) at blink 1
  std::array<WeightedVertices, 2> eyeballs_;
  std::array<WeightedVertices, 2> smiles_;
  std::array<Vec3d, 2> smileOffsets_;  // arc centre relative to the mouth corner
  std::array<Vec3d, 2> smileAxes_;
  WeightedVertices pucker_, puckerPush_;
  WeightedVertices brow_;
};

struct SyntheticDatasetOptions {
  size_t trainCount = 4000;
  size_t testCount = 1000;
  uint64_t seed = 1;
};

// Generates train and test sets (parameters recorded as attributes, labels "train/i", "test/i").
Dataset generateSyntheticDataset(const SyntheticDatasetOptions& options);

}  // namespace n3dmm
