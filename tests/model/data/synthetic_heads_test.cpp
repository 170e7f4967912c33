#include "model/data/synthetic_heads.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "model/data/head_shape.h"
#include "model/geometry/ray_pick.h"

namespace n3dmm {
namespace {

constexpr double kPi = 3.14159265358979323846;

const SyntheticHeadModel& model() {
  static const SyntheticHeadModel instance;
  return instance;
}

Vec3d at(const std::vector<float>& positions, int32_t v) {
  return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
}

std::vector<float> generate(const std::vector<float>& parameters) {
  std::vector<float> positions(model().templateMesh().positions.size());
  model().generate(parameters.data(), positions.data());
  return positions;
}

std::vector<float> withParameter(const std::string& name, float value, std::vector<float> parameters = {}) {
  if (parameters.empty()) parameters = model().neutralParameters();
  parameters[model().parameterIndex(name)] = value;
  return parameters;
}

// The largest displacement between two meshes over the vertices `inside` selects.
template <typename Select>
double largestMove(const std::vector<float>& a, const std::vector<float>& b, Select inside) {
  double largest = 0;
  for (size_t v = 0; v < a.size() / 3; ++v) {
    if (inside(at(a, static_cast<int32_t>(v)))) {
      largest = std::max(largest, length(at(a, static_cast<int32_t>(v)) - at(b, static_cast<int32_t>(v))));
    }
  }
  return largest;
}

bool isCavityTriangle(const Triangle& t) {
  const HeadTemplate& h = model().headTemplate();
  return h.isCavity(static_cast<size_t>(t[0])) || h.isCavity(static_cast<size_t>(t[1])) ||
         h.isCavity(static_cast<size_t>(t[2]));
}

TEST(SyntheticHeads, ParametersAreNamedIdentityRandomFieldsThenExpressions) {
  const auto& names = model().parameterNames();
  ASSERT_EQ(names.size(), model().parameterCount());
  EXPECT_GE(model().identityCount(), 60u);
  for (size_t i = 0; i < model().identityCount(); ++i) {
    EXPECT_EQ(names[i].substr(names[i].size() - 3), "_mm") << names[i];
  }
  EXPECT_EQ(names[model().namedIdentityCount()], "shape_01_mm");
  for (const char* name : {"jaw_open_deg", "jaw_side_mm", "gaze_yaw_deg", "gaze_pitch_deg", "blink_left",
                           "blink_right", "smile_left", "pucker", "cheeks_in", "brow_raise",
                           "upper_lip_raise", "nose_length_mm", "ear_size_mm"}) {
    EXPECT_NO_THROW(model().parameterIndex(name)) << name;
  }
  EXPECT_THROW(model().parameterIndex("smile"), std::runtime_error);
  EXPECT_THROW(model().parameterRange(names.size()), std::runtime_error);
}

TEST(SyntheticHeads, NeutralParametersGiveTheTemplate) {
  EXPECT_EQ(generate(model().neutralParameters()), model().templateMesh().positions);
}

TEST(SyntheticHeads, IdentitySpectrumDecays) {
  const size_t named = model().namedIdentityCount(), count = model().identityCount();
  for (size_t k = named + 1; k < count; ++k)
    EXPECT_LT(model().identitySigma(k), model().identitySigma(k - 1));
  // Per unit each random field moves the skin by 1 mm RMS, so its sigma is its RMS displacement.
  const double first = model().identitySigma(named), last = model().identitySigma(count - 1);
  EXPECT_NEAR(first, 3.0, 1e-9);
  EXPECT_GT(first / last, 20);
  const std::vector<float> shaped = generate(withParameter("shape_05_mm", 1.0f));
  double sumSquares = 0;
  const size_t skin = model().headTemplate().skinVertexCount;
  for (size_t v = 0; v < skin; ++v) {
    sumSquares += std::pow(length(at(shaped, static_cast<int32_t>(v)) -
                                  at(model().templateMesh().positions, static_cast<int32_t>(v))),
                           2);
  }
  EXPECT_NEAR(std::sqrt(sumSquares / skin), 1.0, 0.15);
}

TEST(SyntheticHeads, IdentityMovesEyesRigidlyAndKeepsTheLipsClosed) {
  const HeadTemplate& h = model().headTemplate();
  Random random(5);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<float> parameters = model().neutralParameters();
    model().sampleIdentity(random, parameters.data());
    const std::vector<float> positions = generate(parameters);
    for (int eye = 0; eye < 2; ++eye) {
      const Vec3d centre = model().eyeCentre(parameters.data(), eye);
      EXPECT_GT(length(centre - h.eyeCentres[eye]), 0.1);
      for (int32_t v : h.upperLidRims[eye]) {
        EXPECT_NEAR(length(at(positions, v) - centre), length(at(h.mesh.positions, v) - h.eyeCentres[eye]),
                    1e-3);
      }
      const auto first = static_cast<int32_t>(h.eyeballFirstVertex[eye]);
      EXPECT_NEAR(length(at(positions, first) - centre),
                  length(at(h.mesh.positions, first) - h.eyeCentres[eye]), 1e-3);
    }
    for (size_t k = 0; k < h.upperLipLine.size(); ++k) {
      EXPECT_LT(length(at(positions, h.upperLipLine[k]) - at(positions, h.lowerLipLine[k])), 1e-3);
    }
  }
}

TEST(SyntheticHeads, OpeningTheJawLowersTheChinAndShowsTheCavityBehindTheLips) {
  const HeadTemplate& h = model().headTemplate();
  const std::vector<float> rest = generate(model().neutralParameters());
  const std::vector<float> open = generate(withParameter("jaw_open_deg", 22));
  EXPECT_LT(at(open, h.chinVertex).y, at(rest, h.chinVertex).y - 15);
  EXPECT_LT(length(at(open, h.foreheadVertex) - at(rest, h.foreheadVertex)), 1e-4);
  EXPECT_LT(length(at(open, h.neckRim[0]) - at(rest, h.neckRim[0])), 1e-4);
  const size_t middle = h.upperLipLine.size() / 2;
  EXPECT_GT(at(open, h.upperLipLine[middle]).y - at(open, h.lowerLipLine[middle]).y, 10);
  // Rays straight at the mouth hit the lips at rest and the cavity once it is open.
  const auto& triangles = h.mesh.triangles;
  const double y = h.mouthCentre.y - 4;
  int cavityHits = 0;
  for (double x : {-10.0, -5.0, 0.0, 5.0, 10.0}) {
    const std::array<float, 3> origin{static_cast<float>(x), static_cast<float>(y), 300}, back{0, 0, -1};
    const auto atRest = pickVertex(rest.data(), rest.size() / 3, triangles, origin, back);
    const auto opened = pickVertex(open.data(), open.size() / 3, triangles, origin, back);
    ASSERT_TRUE(atRest && opened) << x;
    EXPECT_FALSE(isCavityTriangle(triangles[atRest->triangle])) << x;
    cavityHits += isCavityTriangle(triangles[opened->triangle]);
  }
  EXPECT_EQ(cavityHits, 5) << "an open mouth shows a hole or skin instead of the cavity";
}

TEST(SyntheticHeads, BrowRaiseLiftsTheBrowsOnly) {
  const HeadTemplate& h = model().headTemplate();
  const std::vector<float> rest = generate(model().neutralParameters());
  const std::vector<float> raised = generate(withParameter("brow_raise", 1));
  double lift = 0;
  for (size_t v = 0; v < h.skinVertexCount; ++v) {
    const Vec3d p = at(rest, static_cast<int32_t>(v));
    if (p.z > 60 && std::abs(std::abs(p.x) - 30) < 8 && std::abs(p.y - 32) < 4) {
      lift = std::max(lift, at(raised, static_cast<int32_t>(v)).y - p.y);
    }
  }
  EXPECT_GT(lift, 2.0);
  EXPECT_LT(largestMove(rest, raised, [](Vec3d p) { return p.y < 0; }), 1e-4);
}

TEST(SyntheticHeads, BlinkClosesTheLidsOntoTheLowerRim) {
  const HeadTemplate& h = model().headTemplate();
  const std::vector<float> closed = generate(withParameter("blink_left", 1));
  const std::vector<float> rest = generate(model().neutralParameters());
  const size_t middle = h.upperLidRims[0].size() / 2;
  const Vec3d upper = at(closed, h.upperLidRims[0][middle]);
  double nearest = 1e30;
  for (int32_t v : h.lowerLidRims[0]) nearest = std::min(nearest, length(at(closed, v) - upper));
  EXPECT_LT(nearest, 2.5);
  EXPECT_GT(length(at(rest, h.upperLidRims[0][middle]) - upper), 5);
  // The right eye stays open.
  EXPECT_LT(length(at(rest, h.upperLidRims[1][middle]) - at(closed, h.upperLidRims[1][middle])), 1e-4);
}

TEST(SyntheticHeads, GazeTurnsTheEyeballsAboutTheirCentres) {
  const HeadTemplate& h = model().headTemplate();
  const std::vector<float> rest = generate(model().neutralParameters());
  const std::vector<float> turned = generate(withParameter("gaze_yaw_deg", 20));
  for (int eye = 0; eye < 2; ++eye) {
    Vec3d frontBefore, frontAfter;
    for (size_t i = 0; i < h.eyeballVertexCount; ++i) {
      const auto v = static_cast<int32_t>(h.eyeballFirstVertex[eye] + i);
      EXPECT_NEAR(length(at(turned, v) - h.eyeCentres[eye]), length(at(rest, v) - h.eyeCentres[eye]), 1e-4);
      if (at(rest, v).z > frontBefore.z) frontBefore = at(rest, v), frontAfter = at(turned, v);
    }
    EXPECT_NEAR(frontAfter.x - frontBefore.x, h.eyeballRadius * std::sin(20 * kPi / 180), 1.0);
  }
  EXPECT_LT(largestMove(rest, turned, [&](Vec3d p) { return p.z < 50; }), 1e-4);
}

TEST(SyntheticHeads, SmilesArcTheCornersUpAndFrownsDown) {
  const HeadTemplate& h = model().headTemplate();
  const std::vector<float> rest = generate(model().neutralParameters());
  const std::vector<float> smile = generate(withParameter("smile_left", 1, withParameter("smile_right", 1)));
  const std::vector<float> frown =
      generate(withParameter("smile_left", -1, withParameter("smile_right", -1)));
  for (int32_t corner : {h.upperLipLine.front(), h.upperLipLine.back()}) {
    EXPECT_GT(at(smile, corner).y - at(rest, corner).y, 4);
    EXPECT_LT(at(smile, corner).z, at(rest, corner).z);
    EXPECT_LT(at(frown, corner).y - at(rest, corner).y, -4);
  }
}

TEST(SyntheticHeads, MouthSideMovesTheChinSidewaysAndCheeksInDrawsTheCheeksIn) {
  const HeadTemplate& h = model().headTemplate();
  const std::vector<float> rest = generate(model().neutralParameters());
  const std::vector<float> side = generate(withParameter("jaw_side_mm", 6));
  EXPECT_NEAR(at(side, h.chinVertex).x - at(rest, h.chinVertex).x, 6, 0.5);
  const std::vector<float> sucked = generate(withParameter("cheeks_in", 1));
  double inward = 0;
  for (size_t v = 0; v < h.skinVertexCount; ++v) {
    const Vec3d p = at(rest, static_cast<int32_t>(v));
    if (p.x > 40 && p.x < 55 && std::abs(p.y + 32) < 5 && p.z > 40)
      inward = std::max(inward, p.x - at(sucked, static_cast<int32_t>(v)).x);
  }
  EXPECT_GT(inward, 3);
}

TEST(SyntheticHeads, LipRaiseAndDepressPartTheLipsAndPuckerPushesThemForward) {
  const HeadTemplate& h = model().headTemplate();
  const size_t middle = h.upperLipLine.size() / 2;
  const std::vector<float> rest = generate(model().neutralParameters());
  const std::vector<float> bared =
      generate(withParameter("upper_lip_raise", 1, withParameter("lower_lip_depress", 1)));
  EXPECT_GT(at(bared, h.upperLipLine[middle]).y - at(rest, h.upperLipLine[middle]).y, 3);
  EXPECT_LT(at(bared, h.lowerLipLine[middle]).y - at(rest, h.lowerLipLine[middle]).y, -3);
  const std::vector<float> pucker = generate(withParameter("pucker", 1));
  EXPECT_GT(at(pucker, h.upperLipLine[middle]).z - at(rest, h.upperLipLine[middle]).z, 3);
  const int32_t corner = h.upperLipLine.back();
  EXPECT_LT(at(pucker, corner).x, at(rest, corner).x - 2);  // the left corner moves in
}

TEST(SyntheticHeads, ExpressionsFollowTheSubject) {
  // On a subject with a longer face, the jaw turns about the subject's hinge: the lips still part at the
  // lip line and the chin still drops.
  const HeadTemplate& h = model().headTemplate();
  std::vector<float> subject = withParameter("face_height_mm", 8, withParameter("jaw_width_mm", 8));
  const std::vector<float> rest = generate(subject);
  const std::vector<float> open = generate(withParameter("jaw_open_deg", 20, subject));
  EXPECT_LT(at(open, h.chinVertex).y, at(rest, h.chinVertex).y - 15);
  for (size_t k = 0; k < h.upperLipLine.size(); ++k) {
    EXPECT_LT(length(at(rest, h.upperLipLine[k]) - at(rest, h.lowerLipLine[k])), 1e-3);
  }
}

}  // namespace
}  // namespace n3dmm
