#pragma once
// The default dataset's generator: a procedural, licence-clean head model on one fixed template (head
// surface with the mouth cavity, two eyeballs; millimetres, see head_template.h).
//
// Parameters, in this order and in natural units (see parameterNames()):
//   named identity factors, millimetres, smooth displacement fields with compact falloff (prior: normal,
//   truncated at 2.5 sigma): head width, length and height, face width and height, jaw width, chin length
//   and protrusion, nose length, width, bridge and tip, brows, cheeks, eye spacing, lips, forehead slope,
//   ear size and protrusion, neck width;
//   shape_01_mm .. shape_48_mm: smooth random fields along the skin's outward direction with a decaying
//   spectrum (prior sigma falls as k^-1.1 while the fields' wavelength shortens as k^-1/2), like a real
//   3DMM's principal components;
//   expression actions: jaw opening (degrees, a rotation about a hinge in front of the ears), jaw sideways
//   (mm), smile left / right (-1 .. 1; the mouth corners travel along arcs, up and back or down), pucker
//   (-1 .. 1; the corners swing forward and inward, or back and outward), upper lip raise and lower lip
//   depress (0 .. 1; rotations of each lip about a pivot behind it, which part the lips), mouth raise
//   (0 .. 1), cheeks in (0 .. 1; suction), brow raise (-1 .. 1), blink left / right (0 open .. 1 closed; the
//   lids rotate about the eye's horizontal axis), gaze yaw and pitch (degrees; the eyeballs rotate about
//   their centres).
// Identity moves the points the expressions turn about (eye centres, jaw hinge, mouth corners) with the
// skin, so every expression stays correct on every subject.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "model/core/random.h"
#include "model/data/head_template.h"
#include "model/geometry/mesh.h"

namespace n3dmm {

class SyntheticHeadModel {
 public:
  SyntheticHeadModel();  // builds the template and the deformation fields once; deterministic

  const Mesh& templateMesh() const { return head_.mesh; }
  // The template with its landmarks (lid rims, lip lines, eye centres, jaw hinge, chin, forehead, nose tip).
  const HeadTemplate& headTemplate() const { return head_; }
  const std::vector<std::string>& parameterNames() const { return parameterNames_; }
  size_t parameterCount() const { return parameterNames_.size(); }
  size_t identityCount() const { return firstExpression_; }  // identity parameters come first
  size_t namedIdentityCount() const;
  // Index of a named parameter; throws std::runtime_error naming the unknown parameter.
  size_t parameterIndex(const std::string& name) const;
  // The prior's support for parameter `index`: [-2.5 sigma, 2.5 sigma] for identity, the range for
  // expressions.
  std::pair<float, float> parameterRange(size_t index) const;
  double identitySigma(size_t index) const;  // the prior's standard deviation of an identity parameter
  // All zeros: generate() then gives the template exactly.
  std::vector<float> neutralParameters() const { return std::vector<float>(parameterCount(), 0.0f); }

  // Draws the identity parameters from the prior into parameters[0, identityCount()).
  void sampleIdentity(Random& random, float* parameters) const;

  // Writes the deformed template's positions for the parameters (parameterCount() floats) into positions
  // (vertexCount() * 3 floats).
  void generate(const float* parameters, float* positions) const;
  // The same in two steps: identity alone (per subject), then the expressions on top of it (per frame).
  void generateIdentity(const float* parameters, float* positions) const;
  void applyExpression(const float* parameters, float* positions) const;

  // A subject's own way of performing an expression: a smooth displacement of the mobile face (zero on
  // the scalp, neck and about the eyes), the sum of styleFieldCount() fixed fields, each of RMS 1 mm per
  // unit over the skin before the mobility mask, weighted by the coefficients. Added to a frame scaled by
  // the expression's intensity. Throws std::runtime_error for the wrong number of coefficients.
  size_t styleFieldCount() const;
  std::vector<float> expressionStyle(const std::vector<float>& coefficients) const;

  // Where an eye's centre (eye 0 left, 1 right) is for the identity in the parameters.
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
    std::vector<Vec3d> displacement;  // per identity parameter, per unit
  };
  Anchor anchorAt(Vec3d point) const;
  Vec3d anchorPosition(const Anchor& anchor, const float* parameters) const;
  void buildIdentityFields();
  void buildStyleFields();
  void buildMouthActions();
  void buildEyeActions();

  HeadTemplate head_;
  std::vector<std::string> parameterNames_;
  size_t firstExpression_ = 0;
  std::function<Vec3d(size_t, Vec3d)> identityAt_;  // identity parameter's displacement per unit at a point
  std::vector<std::vector<float>> identityFields_;  // per identity parameter: vertexCount() * 3 floats
  std::vector<int32_t> styleVertices_;              // the vertices the style fields move
  std::vector<std::vector<float>> styleFields_;     // per style field: 3 floats per style vertex
  std::vector<int> lipSide_;                        // per vertex: 1 upper lip side, -1 lower, 0 neither
  Anchor jawHinge_, mouthCentre_, upperLipPivot_, lowerLipPivot_;
  std::array<Anchor, 2> eyes_, mouthCorners_;
  WeightedVertices jaw_, upperLip_, lowerLip_, mouthRaise_, cheeks_, pucker_, puckerPush_, brow_;
  std::array<WeightedVertices, 2> upperLids_, lowerLids_, eyeballs_, smiles_;
  std::array<Vec3d, 2> smileOffsets_, smileAxes_;
};

}  // namespace n3dmm
