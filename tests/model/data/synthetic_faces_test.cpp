#include "model/data/synthetic_faces.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <unordered_map>

#include "model/geometry/mesh.h"

namespace n3dmm {
namespace {

constexpr double kPi = 3.14159265358979323846;

const SyntheticFaceModel& model() {
  static const SyntheticFaceModel instance;
  return instance;
}

Vec3d at(const float* positions, int32_t v) {
  return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
}

std::vector<float> generate(const std::vector<float>& parameters) {
  std::vector<float> positions(model().templateMesh().positions.size());
  model().generate(parameters.data(), positions.data());
  return positions;
}

std::vector<float> withParameter(const std::string& name, float value) {
  std::vector<float> parameters = model().neutralParameters();
  parameters[model().parameterIndex(name)] = value;
  return parameters;
}

Vec3d rotateAboutX(Vec3d p, Vec3d centre, double angle) {
  const Vec3d d = p - centre;
  return centre + Vec3d{d.x, std::cos(angle) * d.y - std::sin(angle) * d.z,
                        std::sin(angle) * d.y + std::cos(angle) * d.z};
}

Vec3d rotateAboutY(Vec3d p, Vec3d centre, double angle) {
  const Vec3d d = p - centre;
  return centre + Vec3d{std::cos(angle) * d.x + std::sin(angle) * d.z, d.y,
                        -std::sin(angle) * d.x + std::cos(angle) * d.z};
}

double distanceToSegment(Vec3d p, Vec3d a, Vec3d b) {
  const Vec3d ab = b - a;
  const double t = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
  return length(p - (a + ab * t));
}

double distanceToPolyline(Vec3d p, const float* positions, const std::vector<int32_t>& line) {
  double best = 1e30;
  for (size_t i = 1; i < line.size(); ++i) {
    best = std::min(best, distanceToSegment(p, at(positions, line[i - 1]), at(positions, line[i])));
  }
  return best;
}

TEST(SyntheticFacesTemplate, HasAtLeast5000Vertices) {
  const Mesh& mesh = model().templateMesh();
  EXPECT_GE(mesh.vertexCount(), 5000u);
  EXPECT_EQ(mesh.positions.size(), mesh.vertexCount() * 3);
  for (const Triangle& t : mesh.triangles) {
    for (int32_t v : t) ASSERT_TRUE(v >= 0 && static_cast<size_t>(v) < mesh.vertexCount());
  }
}

TEST(SyntheticFacesTemplate, ComponentsAreTheFaceAndTwoEyeballs) {
  const FaceTemplate& face = model().faceTemplate();
  const Mesh& mesh = face.mesh;
  const Components components = connectedComponents(mesh.vertexCount(), mesh.triangles);
  ASSERT_EQ(components.count, 3);
  ASSERT_EQ(face.faceVertexCount + 2 * face.eyeballVertexCount, mesh.vertexCount());
  for (size_t v = 0; v < face.faceVertexCount; ++v) ASSERT_EQ(components.labelOfVertex[v], 0) << v;
  for (int eye = 0; eye < 2; ++eye) {
    for (size_t i = 0; i < face.eyeballVertexCount; ++i) {
      const size_t v = face.eyeballFirstVertex[eye] + i;
      ASSERT_EQ(components.labelOfVertex[v], eye + 1) << v;
      const double r = length(at(mesh.positions.data(), static_cast<int32_t>(v)) - face.eyeCentres[eye]);
      ASSERT_GE(r, face.eyeballRadius - 1e-4);
      ASSERT_LE(r, face.eyeballRadius + face.corneaBulge + 1e-4);
    }
  }
  // The face surface is the big one; the eyeballs sit in the eye openings, the left one at +x.
  EXPECT_GT(face.faceVertexCount, 10 * face.eyeballVertexCount);
  EXPECT_GT(face.eyeCentres[0].x, 20);
  EXPECT_LT(face.eyeCentres[1].x, -20);
}

TEST(SyntheticFacesTemplate, IsHeadSizedInMillimetresAndLooksAlongZ) {
  const FaceTemplate& face = model().faceTemplate();
  const Mesh& mesh = face.mesh;
  const BoundingBox box = boundingBox(mesh.positions.data(), mesh.vertexCount());
  const double width = box.max[0] - box.min[0], height = box.max[1] - box.min[1];
  EXPECT_GE(width, 150);
  EXPECT_LE(width, 200);
  EXPECT_GE(height, 150);
  EXPECT_LE(height, 260);
  // Origin near the head centre; the nose tip is the front-most point, on the midline, below the eyes.
  EXPECT_LT(std::abs(box.min[0] + box.max[0]), 1.0);
  const Vec3d nose = at(mesh.positions.data(), face.noseTipVertex);
  EXPECT_FLOAT_EQ(static_cast<float>(nose.z), box.max[2]);
  EXPECT_LT(std::abs(nose.x), 0.5);
  EXPECT_LT(nose.y, face.eyeCentres[0].y);
  EXPECT_GT(at(mesh.positions.data(), face.foreheadVertex).y, face.eyeCentres[0].y + 30);
  EXPECT_LT(at(mesh.positions.data(), face.chinVertex).y, face.mouthCentre.y - 20);
}

TEST(SyntheticFacesTemplate, TrianglesAreConsistentlyOrientedOutward) {
  const FaceTemplate& face = model().faceTemplate();
  const Mesh& mesh = face.mesh;
  std::set<std::pair<int32_t, int32_t>> directed;
  for (const Triangle& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) {
      ASSERT_TRUE(directed.insert({t[e], t[(e + 1) % 3]}).second) << "directed edge used twice";
    }
  }
  for (const Triangle& t : mesh.triangles) {
    const Vec3d a = at(mesh.positions.data(), t[0]), b = at(mesh.positions.data(), t[1]),
                c = at(mesh.positions.data(), t[2]);
    const Vec3d normal = cross(b - a, c - a), centroid = (a + b + c) * (1.0 / 3);
    const bool onFace = static_cast<size_t>(t[0]) < face.faceVertexCount;
    const int eye = onFace ? -1 : (static_cast<size_t>(t[0]) < face.eyeballFirstVertex[1] ? 0 : 1);
    const Vec3d inside = onFace ? face.surfaceCentre : face.eyeCentres[eye];
    ASSERT_GT(dot(normal, centroid - inside), 0)
        << "triangle faces inward at " << centroid.x << ", " << centroid.y << ", " << centroid.z;
  }
}

TEST(SyntheticFacesTemplate, TrianglesAreWellShapedWithoutDuplicates) {
  const Mesh& mesh = model().templateMesh();
  std::vector<double> edges;
  double minAngle = 180;
  std::set<std::array<int32_t, 3>> seen;
  for (const Triangle& t : mesh.triangles) {
    std::array<int32_t, 3> sorted = t;
    std::sort(sorted.begin(), sorted.end());
    ASSERT_TRUE(seen.insert(sorted).second) << "duplicate triangle";
    ASSERT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    for (int k = 0; k < 3; ++k) {
      const Vec3d p = at(mesh.positions.data(), t[k]);
      const Vec3d u = at(mesh.positions.data(), t[(k + 1) % 3]) - p,
                  w = at(mesh.positions.data(), t[(k + 2) % 3]) - p;
      minAngle = std::min(minAngle, std::acos(dot(u, w) / (length(u) * length(w))) * 180 / kPi);
      edges.push_back(length(u));
    }
  }
  std::sort(edges.begin(), edges.end());
  const double median = edges[edges.size() / 2];
  EXPECT_GE(minAngle, 10.0);
  EXPECT_GT(edges.front(), 0.4 * median);
  EXPECT_LT(edges[edges.size() * 99 / 100], 1.7 * median) << "99% of the edges within 1.7 times the median";
  EXPECT_LT(edges.back(), 3.0 * median);
  // No duplicate vertices: none closer than 0.2 mm (hash grid of that cell size; the closest pairs are
  // across the mouth slit, next to its corners).
  const double cell = 0.2;
  std::unordered_map<int64_t, std::vector<int32_t>> grid;
  auto key = [&](int64_t x, int64_t y, int64_t z) {
    return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791);
  };
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    const Vec3d p = at(mesh.positions.data(), static_cast<int32_t>(v));
    const int64_t cx = static_cast<int64_t>(std::floor(p.x / cell)),
                  cy = static_cast<int64_t>(std::floor(p.y / cell)),
                  cz = static_cast<int64_t>(std::floor(p.z / cell));
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        for (int64_t dz = -1; dz <= 1; ++dz) {
          auto found = grid.find(key(cx + dx, cy + dy, cz + dz));
          if (found == grid.end()) continue;
          for (int32_t other : found->second) {
            ASSERT_GT(length(at(mesh.positions.data(), other) - p), cell)
                << "vertices " << v << " and " << other;
          }
        }
      }
    }
    grid[key(cx, cy, cz)].push_back(static_cast<int32_t>(v));
  }
}

TEST(SyntheticFacesTemplate, FaceHasOuterEyeAndMouthBoundaries) {
  const FaceTemplate& face = model().faceTemplate();
  const Mesh& mesh = face.mesh;
  std::set<std::pair<int32_t, int32_t>> directed;
  for (const Triangle& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) directed.insert({t[e], t[(e + 1) % 3]});
  }
  std::map<int32_t, int32_t> next;
  for (const auto& [a, b] : directed) {
    if (directed.count({b, a})) continue;
    ASSERT_TRUE(next.emplace(a, b).second) << "boundary vertex " << a << " is pinched";
    ASSERT_LT(static_cast<size_t>(a), face.faceVertexCount) << "eyeballs are closed";
  }
  std::vector<std::set<int32_t>> loops;
  std::set<int32_t> visited;
  for (const auto& [start, unused] : next) {
    if (visited.count(start)) continue;
    std::set<int32_t> loop;
    for (int32_t v = start; !visited.count(v); v = next.at(v)) {
      visited.insert(v);
      loop.insert(v);
    }
    loops.push_back(loop);
  }
  ASSERT_EQ(loops.size(), 4u) << "outer boundary, two eye openings and the mouth slit";
  auto isLoop = [&](const std::vector<int32_t>& a, const std::vector<int32_t>& b) {
    std::set<int32_t> vertices(a.begin(), a.end());
    vertices.insert(b.begin(), b.end());
    return std::find(loops.begin(), loops.end(), vertices) != loops.end();
  };
  for (int eye = 0; eye < 2; ++eye) {
    EXPECT_TRUE(isLoop(face.upperLidRims[eye], face.lowerLidRims[eye])) << "eye " << eye;
    EXPECT_EQ(face.upperLidRims[eye].front(), face.lowerLidRims[eye].front());
    EXPECT_EQ(face.upperLidRims[eye].back(), face.lowerLidRims[eye].back());
  }
  EXPECT_TRUE(isLoop(face.upperLipLine, face.lowerLipLine));
  EXPECT_EQ(face.upperLipLine.front(), face.lowerLipLine.front());
  EXPECT_EQ(face.upperLipLine.back(), face.lowerLipLine.back());
  // The lips are apart at rest (no duplicate vertices) but only just.
  const size_t middle = face.upperLipLine.size() / 2;
  const double gap = length(at(mesh.positions.data(), face.upperLipLine[middle]) -
                            at(mesh.positions.data(), face.lowerLipLine[middle]));
  EXPECT_GT(gap, 0.3);
  EXPECT_LT(gap, 3.0);
}

TEST(SyntheticFacesModel, ParametersAreNamedAndIndexed) {
  const std::vector<std::string>& names = model().parameterNames();
  EXPECT_GE(names.size(), 8u + 6u);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(model().parameterIndex(names[i]), i);
    const auto [low, high] = model().parameterRange(i);
    EXPECT_LT(low, high) << names[i];
  }
  EXPECT_EQ(model().parameterRange(model().parameterIndex("jaw_open_deg")), std::make_pair(0.0f, 25.0f));
  try {
    model().parameterIndex("nose_colour");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("nose_colour"), std::string::npos);
  }
}

TEST(SyntheticFacesModel, NeutralParametersGiveTheTemplate) {
  EXPECT_EQ(generate(model().neutralParameters()), model().templateMesh().positions);
}

TEST(SyntheticFacesModel, SampledParametersFollowThePrior) {
  Random random(7);
  const size_t count = 4000, jaw = model().parameterIndex("jaw_open_deg");
  const size_t faceWidth = model().parameterIndex("face_width_mm");
  const size_t blinkLeft = model().parameterIndex("blink_left"),
               blinkRight = model().parameterIndex("blink_right");
  size_t closedMouths = 0, bothClosed = 0;
  double sum = 0, sumSquares = 0;
  for (size_t i = 0; i < count; ++i) {
    const std::vector<float> p = model().sampleParameters(random);
    ASSERT_EQ(p.size(), model().parameterCount());
    for (size_t k = 0; k < p.size(); ++k) {
      const auto [low, high] = model().parameterRange(k);
      ASSERT_TRUE(p[k] >= low && p[k] <= high) << model().parameterNames()[k] << " = " << p[k];
    }
    closedMouths += p[jaw] == 0;
    bothClosed += p[blinkLeft] > 0.7f && p[blinkRight] > 0.7f;
    sum += p[faceWidth];
    sumSquares += p[faceWidth] * p[faceWidth];
  }
  const double mean = sum / count, sigma = std::sqrt(sumSquares / count - mean * mean);
  const double range = model().parameterRange(faceWidth).second;  // 2.5 sigma of the prior
  EXPECT_LT(std::abs(mean), 0.05 * range);
  EXPECT_NEAR(sigma, 0.946 * range / 2.5, 0.05 * range / 2.5);  // a normal truncated at 2.5 sigma
  EXPECT_NEAR(static_cast<double>(closedMouths) / count, 0.35, 0.04);
  EXPECT_GT(bothClosed, count / 20);
}

TEST(SyntheticFacesModel, SameSeedGivesIdenticalDataAndOtherSeedsDiffer) {
  SyntheticDatasetOptions options;
  options.trainCount = 12;
  options.testCount = 4;
  options.seed = 42;
  const Dataset first = generateSyntheticDataset(options), second = generateSyntheticDataset(options);
  ASSERT_EQ(first.train.positions.size(), second.train.positions.size());
  EXPECT_EQ(0, std::memcmp(first.train.positions.data(), second.train.positions.data(),
                           first.train.positions.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(first.test.positions.data(), second.test.positions.data(),
                           first.test.positions.size() * sizeof(float)));
  EXPECT_EQ(first.train.attributes, second.train.attributes);
  options.seed = 43;
  const Dataset other = generateSyntheticDataset(options);
  EXPECT_NE(first.train.positions, other.train.positions);
  EXPECT_NE(first.train.attributes, other.train.attributes);
}

TEST(SyntheticFacesModel, DatasetRecordsSplitsLabelsAndParameters) {
  SyntheticDatasetOptions options;
  options.trainCount = 6;
  options.testCount = 3;
  const Dataset dataset = generateSyntheticDataset(options);
  const size_t vertexCount = model().templateMesh().vertexCount(), parameterCount = model().parameterCount();
  EXPECT_EQ(dataset.templateMesh.positions, model().templateMesh().positions);
  EXPECT_EQ(dataset.templateMesh.triangles, model().templateMesh().triangles);
  EXPECT_EQ(dataset.attributeNames, model().parameterNames());
  EXPECT_EQ(dataset.train.count, 6u);
  EXPECT_EQ(dataset.test.count, 3u);
  EXPECT_EQ(dataset.validation.count, 0u);
  EXPECT_EQ(dataset.train.positions.size(), 6 * vertexCount * 3);
  EXPECT_EQ(dataset.test.attributes.size(), 3 * parameterCount);
  EXPECT_EQ(dataset.train.labels.front(), "train/0");
  EXPECT_EQ(dataset.test.labels.back(), "test/2");
  EXPECT_FALSE(dataset.description.empty());
  // Each mesh is the model's output for its recorded parameters.
  for (size_t i = 0; i < dataset.test.count; ++i) {
    const std::vector<float> parameters(dataset.test.attributes.begin() + i * parameterCount,
                                        dataset.test.attributes.begin() + (i + 1) * parameterCount);
    const std::vector<float> positions = generate(parameters);
    EXPECT_EQ(0, std::memcmp(positions.data(), dataset.test.mesh(i, vertexCount),
                             positions.size() * sizeof(float)));
  }
}

TEST(SyntheticFacesModel, RefusesDatasetsTooLargeForMemory) {
  SyntheticDatasetOptions options;
  options.trainCount = 1000000;
  try {
    generateSyntheticDataset(options);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("1000000 train"), std::string::npos) << error.what();
  }
}

TEST(SyntheticFacesModel, PriorSamplesAreFiniteHeadsOutsideTheEyeballs) {
  const FaceTemplate& face = model().faceTemplate();
  Random random(3);
  std::vector<float> positions(face.mesh.positions.size());
  const size_t count = 300;
  double generateSeconds = 0, closestToEye = 1e30;
  for (size_t i = 0; i < count; ++i) {
    const std::vector<float> parameters = model().sampleParameters(random);
    const auto start = std::chrono::steady_clock::now();
    model().generate(parameters.data(), positions.data());
    generateSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (float value : positions) ASSERT_TRUE(std::isfinite(value));
    const BoundingBox box = boundingBox(positions.data(), face.mesh.vertexCount());
    ASSERT_GT(box.min[0], -110);
    ASSERT_LT(box.max[0], 110);
    ASSERT_GT(box.min[1], -170);
    ASSERT_LT(box.max[1], 120);
    ASSERT_GT(box.min[2], -40);
    ASSERT_LT(box.max[2], 140);
    for (int eye = 0; eye < 2; ++eye) {
      const Vec3d centre = model().eyeCentre(parameters.data(), eye);
      for (size_t v = 0; v < face.faceVertexCount; ++v) {
        closestToEye = std::min(closestToEye, length(at(positions.data(), static_cast<int32_t>(v)) - centre));
      }
    }
  }
  // The skin never cuts into an eyeball, whatever the identity, blink or gaze.
  EXPECT_GE(closestToEye, face.eyeballRadius + face.corneaBulge);
  std::printf("[ synthetic faces ] generate: %.3f ms per mesh (%zu vertices)\n",
              1000 * generateSeconds / count, face.mesh.vertexCount());
}

TEST(SyntheticFacesExpression, JawOpeningRotatesTheChinAboutTheHinge) {
  const FaceTemplate& face = model().faceTemplate();
  const float* rest = face.mesh.positions.data();
  const double angle = 20;
  const std::vector<float> open = generate(withParameter("jaw_open_deg", static_cast<float>(angle)));
  const Vec3d chin = at(rest, face.chinVertex), moved = at(open.data(), face.chinVertex);
  const Vec3d expected = rotateAboutX(chin, face.jawHinge, angle * kPi / 180);
  EXPECT_LT(length(moved - expected), 1e-3);
  EXPECT_LT(moved.y, chin.y - 20) << "down";
  EXPECT_LT(moved.z, chin.z - 10) << "and back";
  EXPECT_NEAR(length(moved - face.jawHinge), length(chin - face.jawHinge), 1e-3) << "along the arc";
  for (int32_t v : {face.foreheadVertex, face.noseTipVertex}) {
    EXPECT_EQ(at(open.data(), v).x, at(rest, v).x);
    EXPECT_EQ(at(open.data(), v).y, at(rest, v).y);
    EXPECT_EQ(at(open.data(), v).z, at(rest, v).z);
  }
  // The upper lip stays, the lower lip goes with the jaw: the mouth opens.
  const size_t middle = face.upperLipLine.size() / 2;
  EXPECT_LT(length(at(open.data(), face.upperLipLine[middle]) - at(rest, face.upperLipLine[middle])), 1e-6);
  EXPECT_GT(length(at(open.data(), face.lowerLipLine[middle]) - at(open.data(), face.upperLipLine[middle])),
            25);
  // The cheeks stretch: a vertex on the line from the mouth corner to the ear follows the jaw only partly.
  int32_t cheek = -1;
  double best = 1e30;
  for (size_t v = 0; v < face.faceVertexCount; ++v) {
    const Vec3d p = at(rest, static_cast<int32_t>(v));
    const double d = std::hypot(p.x - 50, p.y - 0.5 * (face.mouthCentre.y + face.jawHinge.y));
    if (d < best) best = d, cheek = static_cast<int32_t>(v);
  }
  const double cheekMove = length(at(open.data(), cheek) - at(rest, cheek));
  const double rigidMove =
      length(rotateAboutX(at(rest, cheek), face.jawHinge, angle * kPi / 180) - at(rest, cheek));
  EXPECT_GT(cheekMove, 0.05 * rigidMove);
  EXPECT_LT(cheekMove, 0.95 * rigidMove);
}

TEST(SyntheticFacesExpression, BlinkBringsTheUpperLidRimToTheLowerLid) {
  const FaceTemplate& face = model().faceTemplate();
  const float* rest = face.mesh.positions.data();
  const std::vector<float> closed = generate(withParameter("blink_left", 1));
  const std::vector<int32_t>& upper = face.upperLidRims[0];
  const std::vector<int32_t>& lower = face.lowerLidRims[0];
  const int32_t middle = upper[upper.size() / 2];
  EXPECT_GT(distanceToPolyline(at(rest, middle), rest, lower), 7.0) << "open at rest";
  for (int32_t v : upper) {
    EXPECT_LT(distanceToPolyline(at(closed.data(), v), closed.data(), lower), 0.5) << "rim vertex " << v;
    // The lid turns about the eye centre, so it slides over the eyeball rather than through it.
    EXPECT_NEAR(length(at(closed.data(), v) - face.eyeCentres[0]), length(at(rest, v) - face.eyeCentres[0]),
                1e-3);
  }
  EXPECT_LT(at(closed.data(), middle).y, at(rest, middle).y - 5) << "the upper lid sweeps down";
  // The other eye stays open.
  for (int32_t v : face.upperLidRims[1]) EXPECT_EQ(at(closed.data(), v).y, at(rest, v).y);
}

TEST(SyntheticFacesExpression, GazeTurnsTheEyeballsRigidlyAboutTheirCentres) {
  const FaceTemplate& face = model().faceTemplate();
  const float* rest = face.mesh.positions.data();
  const std::vector<float> turned = generate(withParameter("gaze_yaw_deg", 20));
  for (int eye = 0; eye < 2; ++eye) {
    for (size_t i = 0; i < face.eyeballVertexCount; ++i) {
      const int32_t v = static_cast<int32_t>(face.eyeballFirstVertex[eye] + i);
      const Vec3d expected = rotateAboutY(at(rest, v), face.eyeCentres[eye], 20 * kPi / 180);
      ASSERT_LT(length(at(turned.data(), v) - expected), 1e-3);
    }
  }
  for (size_t v = 0; v < face.faceVertexCount; ++v) {
    ASSERT_EQ(turned[3 * v], rest[3 * v]);
  }
}

TEST(SyntheticFacesExpression, SmileMovesTheMouthCornerUpAndBackAlongACurve) {
  const FaceTemplate& face = model().faceTemplate();
  const float* rest = face.mesh.positions.data();
  const int32_t left = face.upperLipLine.back(), right = face.upperLipLine.front();
  const std::vector<float> half = generate(withParameter("smile_left", 0.5f));
  const std::vector<float> full = generate(withParameter("smile_left", 1));
  const Vec3d start = at(rest, left), middle = at(half.data(), left), end = at(full.data(), left);
  EXPECT_GT(end.y, start.y + 5) << "up";
  EXPECT_LT(end.z, start.z - 2) << "back";
  EXPECT_GT(end.x, start.x) << "out";
  EXPECT_GT(length(middle - (start + end) * 0.5), 0.2) << "along a curve, not a line";
  EXPECT_EQ(at(full.data(), right).y, at(rest, right).y) << "the other corner stays";
  const std::vector<float> frown = generate(withParameter("smile_left", -1));
  EXPECT_LT(at(frown.data(), left).y, start.y - 5);
}

// PCA (eigenvalues of the Gram matrix of centred samples, by cyclic Jacobi) of a sweep of one expression:
// a rotation traces a curve, so one linear component cannot hold it, while one parameter does exactly.
std::vector<double> principalVariances(const std::vector<std::vector<float>>& samples) {
  const size_t n = samples.size(), d = samples.front().size();
  std::vector<double> mean(d, 0.0);
  for (const auto& s : samples) {
    for (size_t k = 0; k < d; ++k) mean[k] += s[k] / static_cast<double>(n);
  }
  std::vector<std::vector<double>> g(n, std::vector<double>(n, 0.0));
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j <= i; ++j) {
      double sum = 0;
      for (size_t k = 0; k < d; ++k) sum += (samples[i][k] - mean[k]) * (samples[j][k] - mean[k]);
      g[i][j] = g[j][i] = sum;
    }
  }
  for (int sweep = 0; sweep < 60; ++sweep) {
    for (size_t p = 0; p < n; ++p) {
      for (size_t q = p + 1; q < n; ++q) {
        if (std::abs(g[p][q]) < 1e-12) continue;
        const double theta = 0.5 * std::atan2(2 * g[p][q], g[q][q] - g[p][p]);
        const double c = std::cos(theta), s = std::sin(theta);
        for (size_t k = 0; k < n; ++k) {
          const double gkp = g[k][p], gkq = g[k][q];
          g[k][p] = c * gkp - s * gkq;
          g[k][q] = s * gkp + c * gkq;
        }
        for (size_t k = 0; k < n; ++k) {
          const double gpk = g[p][k], gqk = g[q][k];
          g[p][k] = c * gpk - s * gqk;
          g[q][k] = s * gpk + c * gqk;
        }
      }
    }
  }
  std::vector<double> variances(n);
  for (size_t i = 0; i < n; ++i) variances[i] = g[i][i];
  std::sort(variances.rbegin(), variances.rend());
  return variances;
}

TEST(SyntheticFacesExpression, JawOpeningIsNotLinear) {
  std::vector<std::vector<float>> sweep;
  for (int step = 0; step <= 20; ++step)
    sweep.push_back(generate(withParameter("jaw_open_deg", 25.0f * step / 20)));
  const std::vector<double> variances = principalVariances(sweep);
  double total = 0;
  for (double v : variances) total += v;
  // Residual of the best one-component linear model, as an RMS over the moving vertices (about half).
  const double residual = total - variances[0];
  const double movingVertices = 0.5 * static_cast<double>(model().templateMesh().vertexCount());
  const double rmsError = std::sqrt(residual / (sweep.size() * movingVertices));
  EXPECT_GT(rmsError, 0.3) << "millimetres left over by one linear component";
  std::printf(
      "[ synthetic faces ] jaw sweep: one linear component leaves %.2f mm RMS (%.2f%% of the variance)\n",
      rmsError, 100 * residual / total);
}

}  // namespace
}  // namespace n3dmm
