// glTF export read back with tinygltf (positions, faces, normals, linear colours, raw errors, metadata),
// latent walks as morph targets with a weights animation, and the Khronos glTF-Validator on both.
#include "model/io/gltf_export.h"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "model/core/atomic_file.h"
#include "model/geometry/vertex_normals.h"
#include "model/io/latent_walk.h"
#include "model/inference/morphable_model.h"
#include "tests/model/io/export_test_support.h"
#include "tests/model/core/cpu_time.h"

namespace n3dmm {
namespace {

namespace fs = std::filesystem;

const fs::path kDefaultModel = fs::path(N3DMM_SOURCE_DIR) / "resources" / "default-face-model.n3dmm";

MorphableModel& defaultModel() {
  static MorphableModel model = MorphableModel::load(kDefaultModel);
  return model;
}

ExportMesh sampleHeatmapMesh() {
  MorphableModel& model = defaultModel();
  const size_t v = model.vertexCount();
  const float* sample = model.checkpoint().sampleMeshes.mesh(1, v);
  std::vector<float> errors(v);
  for (size_t i = 0; i < v; ++i) errors[i] = 0.001f * static_cast<float>(i % 1000);
  return makeHeatmapExportMesh(std::vector<float>(sample, sample + v * 3), model.checkpoint().templateMesh.triangles,
                               std::move(errors), 0.0f, 1.0f, ColourMap::Viridis);
}

ExportInfo sampleInfo() {
  ExportInfo info;
  info.generator = "n3dmm test";
  info.name = "bundled:1";
  info.properties = {{"source", "bundled:1"}, {"latent_code", "0.5, -1"}};
  info.modelMetadata = {{"dataset", "default faces"}, {"epochs", "15"}};
  return info;
}

MorphWalk bundledWalk(int steps) {
  MorphableModel& model = defaultModel();
  const size_t v = model.vertexCount();
  const std::vector<float> a = model.encode(model.checkpoint().sampleMeshes.mesh(0, v), 1);
  const std::vector<float> b = model.encode(model.checkpoint().sampleMeshes.mesh(5, v), 1);
  return decodeWalk(model, interpolationWalkCodes(a, b, steps));
}

class GltfExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() /
                 ("n3dmm-gltf-" + std::to_string(::getpid()) + "-" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(directory_);
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  fs::path path(const std::string& name) const { return directory_ / name; }
  std::set<std::string> files() const {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(directory_)) names.insert(entry.path().filename().string());
    return names;
  }
  fs::path directory_;
};

void expectStaticMeshReadsBack(const tinygltf::Model& model, const ExportMesh& mesh) {
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.meshes[0].primitives.size(), 1u);
  const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
  EXPECT_EQ(primitive.mode, TINYGLTF_MODE_TRIANGLES);
  ASSERT_EQ(primitive.attributes.count("POSITION"), 1u);
  ASSERT_EQ(primitive.attributes.count("NORMAL"), 1u);
  ASSERT_EQ(primitive.attributes.count("COLOR_0"), 1u);
  ASSERT_EQ(primitive.attributes.count("_ERROR"), 1u);

  const std::vector<float> positions = testing::gltfFloats(model, primitive.attributes.at("POSITION"));
  ASSERT_EQ(positions.size(), mesh.positions.size());
  for (size_t i = 0; i < positions.size(); ++i) ASSERT_NEAR(positions[i], mesh.positions[i], 1e-6f) << i;
  EXPECT_EQ(positions, mesh.positions);  // in fact bit-exact
  const tinygltf::Accessor& position = model.accessors[static_cast<size_t>(primitive.attributes.at("POSITION"))];
  const BoundingBox box = boundingBox(mesh.positions.data(), mesh.vertexCount());
  ASSERT_EQ(position.minValues.size(), 3u);
  ASSERT_EQ(position.maxValues.size(), 3u);
  for (size_t axis = 0; axis < 3; ++axis) {
    EXPECT_EQ(position.minValues[axis], static_cast<double>(box.min[axis]));
    EXPECT_EQ(position.maxValues[axis], static_cast<double>(box.max[axis]));
  }
  EXPECT_EQ(testing::gltfFloats(model, primitive.attributes.at("NORMAL")), mesh.normals);
  const std::vector<float> colours = testing::gltfFloats(model, primitive.attributes.at("COLOR_0"));
  ASSERT_EQ(colours.size(), mesh.colours.size());
  for (size_t i = 0; i < colours.size(); ++i) ASSERT_EQ(colours[i], srgbToLinear(mesh.colours[i])) << i;
  EXPECT_EQ(testing::gltfFloats(model, primitive.attributes.at("_ERROR")), mesh.errors);
  EXPECT_EQ(testing::gltfTriangles(model, primitive.indices), mesh.triangles);

  ASSERT_EQ(model.nodes.size(), 1u);
  EXPECT_EQ(model.nodes[0].mesh, 0);
  ASSERT_EQ(model.scenes.size(), 1u);
  EXPECT_EQ(model.scenes[0].nodes, std::vector<int>{0});
  EXPECT_EQ(model.defaultScene, 0);
  ASSERT_EQ(model.materials.size(), 1u);
  EXPECT_EQ(model.materials[0].pbrMetallicRoughness.metallicFactor, 0.0);
  EXPECT_EQ(model.asset.version, "2.0");
  EXPECT_EQ(model.asset.generator, "n3dmm test");
  EXPECT_EQ(model.asset.extras.Get("source").Get<std::string>(), "bundled:1");
  EXPECT_EQ(model.asset.extras.Get("latent_code").Get<std::string>(), "0.5, -1");
  EXPECT_EQ(model.asset.extras.Get("model").Get("epochs").Get<std::string>(), "15");
  EXPECT_EQ(model.meshes[0].name, "bundled:1");
}

TEST_F(GltfExportTest, GlbRoundTripsThroughTinygltf) {
  const ExportMesh mesh = sampleHeatmapMesh();
  exportMesh(path("face.glb"), mesh, sampleInfo());
  EXPECT_EQ(files(), std::set<std::string>{"face.glb"});
  const std::string bytes = readFileBytes(path("face.glb"));
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  expectStaticMeshReadsBack(testing::loadGltf(path("face.glb")), mesh);
}

TEST_F(GltfExportTest, GltfWithBinRoundTripsThroughTinygltf) {
  const ExportMesh mesh = sampleHeatmapMesh();
  exportMesh(path("face.gltf"), mesh, sampleInfo());
  EXPECT_EQ(files(), (std::set<std::string>{"face.gltf", "face.bin"}));
  const std::string json = readFileBytes(path("face.gltf"));
  EXPECT_NE(json.find("\"uri\": \"face.bin\""), std::string::npos);
  EXPECT_EQ(json.find("data:"), std::string::npos);  // the buffer is external, not embedded
  expectStaticMeshReadsBack(testing::loadGltf(path("face.gltf")), mesh);
}

TEST_F(GltfExportTest, BufferUriOfANameWithSpacesIsPercentEncoded) {
  // A URI may not hold a space (RFC 3986, which glTF follows); the file itself keeps the plain name.
  // (Debian's tinygltf 2.7 does not decode URIs, so the validator, which does, reads this one back.)
  exportMesh(path("my face.gltf"), sampleHeatmapMesh(), sampleInfo());
  EXPECT_EQ(files(), (std::set<std::string>{"my face.gltf", "my face.bin"}));
  EXPECT_NE(readFileBytes(path("my face.gltf")).find("\"uri\": \"my%20face.bin\""), std::string::npos);
  testing::expectValidGltf(path("my face.gltf"));
}

TEST_F(GltfExportTest, ColourlessMeshHasNoColourOrErrorAttributes) {
  const Checkpoint& checkpoint = defaultModel().checkpoint();
  exportMesh(path("plain.glb"), makeExportMesh(checkpoint.templateMesh.positions, checkpoint.templateMesh.triangles));
  const tinygltf::Model model = testing::loadGltf(path("plain.glb"));
  ASSERT_EQ(model.meshes.size(), 1u);
  EXPECT_EQ(model.meshes[0].primitives[0].attributes.size(), 2u);  // POSITION and NORMAL
  EXPECT_EQ(model.asset.generator, "n3dmm");
  testing::expectValidGltf(path("plain.glb"));
}

TEST_F(GltfExportTest, WalkBakesEveryFrameAsAMorphTargetWithAOneHotWeightsAnimation) {
  const int steps = 30;
  MorphWalk walk = bundledWalk(steps);
  ASSERT_EQ(walk.frames.size(), static_cast<size_t>(steps));
  walk.secondsPerFrame = 0.25f;
  const double start = n3dmm::testing::threadCpuSeconds();  // CPU time: load elsewhere does not inflate it
  writeMorphWalkGltf(path("walk.glb"), walk, sampleInfo());
  const double seconds = n3dmm::testing::threadCpuSeconds() - start;
  EXPECT_LT(seconds, 1.0);
  EXPECT_LT(fs::file_size(path("walk.glb")), 10u * 1000 * 1000);

  const tinygltf::Model model = testing::loadGltf(path("walk.glb"));
  ASSERT_EQ(model.meshes.size(), 1u);
  const tinygltf::Mesh& mesh = model.meshes[0];
  const tinygltf::Primitive& primitive = mesh.primitives.at(0);
  const std::vector<float> base = testing::gltfFloats(model, primitive.attributes.at("POSITION"));
  EXPECT_EQ(base, walk.frames[0]);
  EXPECT_EQ(testing::gltfTriangles(model, primitive.indices), walk.triangles);
  ASSERT_EQ(primitive.targets.size(), static_cast<size_t>(steps));
  EXPECT_EQ(mesh.weights, std::vector<double>(static_cast<size_t>(steps), 0.0));
  const tinygltf::Value& names = mesh.extras.Get("targetNames");
  ASSERT_TRUE(names.IsArray());
  ASSERT_EQ(names.ArrayLen(), static_cast<size_t>(steps));
  EXPECT_EQ(names.Get(0).Get<std::string>(), "frame 0");
  EXPECT_EQ(names.Get(29).Get<std::string>(), "frame 29");

  double largestDeviation = 0;
  for (size_t k = 0; k < walk.frames.size(); ++k) {
    const std::map<std::string, int>& target = primitive.targets[k];
    ASSERT_EQ(target.count("POSITION"), 1u);
    ASSERT_EQ(target.count("NORMAL"), 1u);
    const std::vector<float> delta = testing::gltfFloats(model, target.at("POSITION"));
    ASSERT_EQ(delta.size(), base.size());
    // What a viewer shows at weight 1 on target k: base + delta, in float.
    for (size_t i = 0; i < delta.size(); ++i) {
      const float shown = base[i] + delta[i];
      largestDeviation = std::max(largestDeviation, std::fabs(static_cast<double>(shown) - walk.frames[k][i]));
    }
    const tinygltf::Accessor& accessor = model.accessors[static_cast<size_t>(target.at("POSITION"))];
    const BoundingBox box = boundingBox(delta.data(), delta.size() / 3);
    ASSERT_EQ(accessor.minValues.size(), 3u);
    for (size_t axis = 0; axis < 3; ++axis) {
      EXPECT_EQ(accessor.minValues[axis], static_cast<double>(box.min[axis]));
      EXPECT_EQ(accessor.maxValues[axis], static_cast<double>(box.max[axis]));
    }
    // Normal deltas give frame k's own normals.
    const std::vector<float> normalDelta = testing::gltfFloats(model, target.at("NORMAL"));
    const std::vector<float> baseNormals = testing::gltfFloats(model, primitive.attributes.at("NORMAL"));
    const std::vector<float> expected = computeVertexNormals(Mesh{walk.frames[k], walk.triangles});
    for (size_t i = 0; i < expected.size(); i += 101) {
      EXPECT_NEAR(baseNormals[i] + normalDelta[i], expected[i], 1e-6f) << k << " " << i;
    }
  }
  EXPECT_LE(largestDeviation, 1e-6);

  ASSERT_EQ(model.animations.size(), 1u);
  const tinygltf::Animation& animation = model.animations[0];
  ASSERT_EQ(animation.channels.size(), 1u);
  EXPECT_EQ(animation.channels[0].target_path, "weights");
  EXPECT_EQ(animation.channels[0].target_node, 0);
  ASSERT_EQ(animation.samplers.size(), 1u);
  EXPECT_EQ(animation.samplers[0].interpolation, "LINEAR");
  const std::vector<float> times = testing::gltfFloats(model, animation.samplers[0].input);
  const std::vector<float> weights = testing::gltfFloats(model, animation.samplers[0].output);
  ASSERT_EQ(times.size(), static_cast<size_t>(steps));
  ASSERT_EQ(weights.size(), static_cast<size_t>(steps * steps));
  for (size_t k = 0; k < times.size(); ++k) {
    EXPECT_FLOAT_EQ(times[k], 0.25f * static_cast<float>(k));
    for (size_t t = 0; t < times.size(); ++t) ASSERT_EQ(weights[k * times.size() + t], k == t ? 1.0f : 0.0f);
  }
  const tinygltf::Accessor& input = model.accessors[static_cast<size_t>(animation.samplers[0].input)];
  EXPECT_EQ(input.minValues, std::vector<double>{0.0});
  EXPECT_EQ(input.maxValues, std::vector<double>{static_cast<double>(times.back())});
}

TEST_F(GltfExportTest, StepWalkAsGltfWithBinReadsBack) {
  MorphWalk walk = bundledWalk(4);
  walk.interpolation = WalkInterpolation::Step;
  walk.morphNormals = false;
  walk.frameNames = {"a", "b", "c", "d"};
  writeMorphWalkGltf(path("walk.gltf"), walk);
  EXPECT_EQ(files(), (std::set<std::string>{"walk.gltf", "walk.bin"}));
  const tinygltf::Model model = testing::loadGltf(path("walk.gltf"));
  ASSERT_EQ(model.animations.size(), 1u);
  EXPECT_EQ(model.animations[0].samplers.at(0).interpolation, "STEP");
  const tinygltf::Primitive& primitive = model.meshes.at(0).primitives.at(0);
  ASSERT_EQ(primitive.targets.size(), 4u);
  EXPECT_EQ(primitive.targets[2].count("NORMAL"), 0u);
  EXPECT_EQ(model.meshes[0].extras.Get("targetNames").Get(3).Get<std::string>(), "d");
  testing::expectValidGltf(path("walk.gltf"));
}

TEST_F(GltfExportTest, InvalidWalksAreRefused) {
  MorphWalk walk = bundledWalk(3);
  const auto expectRefused = [&](const MorphWalk& bad, const std::string& detail) {
    try {
      writeMorphWalkGltf(path("walk.glb"), bad);
      ADD_FAILURE() << "expected a throw: " << detail;
    } catch (const std::runtime_error& error) {
      EXPECT_EQ(std::string(error.what()).rfind(path("walk.glb").string() + ": ", 0), 0u) << error.what();
      EXPECT_NE(std::string(error.what()).find(detail), std::string::npos) << error.what();
    }
  };
  MorphWalk bad = walk;
  bad.frames.resize(1);
  bad.frameNames.resize(1);
  expectRefused(bad, "at least 2 frames");
  bad = walk;
  bad.frameNames.pop_back();
  expectRefused(bad, "one name per frame");
  bad = walk;
  bad.frames[2].pop_back();
  expectRefused(bad, "frame 2");
  bad = walk;
  bad.secondsPerFrame = 0;
  expectRefused(bad, "time per frame");
  EXPECT_TRUE(files().empty());
  try {
    writeMorphWalkGltf(path("walk.obj"), walk);
    ADD_FAILURE() << "expected a throw for .obj";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(".glb or .gltf"), std::string::npos) << error.what();
  }
}

// The rotation a quaternion (x, y, z, w) applies to a point.
std::array<double, 3> rotated(const std::vector<float>& q, const std::array<double, 3>& p) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  // v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
  const std::array<double, 3> uv = {y * p[2] - z * p[1], z * p[0] - x * p[2], x * p[1] - y * p[0]};
  const std::array<double, 3> uuv = {y * uv[2] - z * uv[1], z * uv[0] - x * uv[2], x * uv[1] - y * uv[0]};
  return {p[0] + 2 * (w * uv[0] + uuv[0]), p[1] + 2 * (w * uv[1] + uuv[1]), p[2] + 2 * (w * uv[2] + uuv[2])};
}

TEST_F(GltfExportTest, TurntableTurnsTheMeshOnceAboutTheVerticalAxisThroughItsCentre) {
  const ExportMesh mesh = sampleHeatmapMesh();
  writeTurntableGltf(path("turn.glb"), mesh, 8.0f, sampleInfo());
  const tinygltf::Model model = testing::loadGltf(path("turn.glb"));
  // The geometry is written as it is; the nodes do the turning.
  const tinygltf::Primitive& primitive = model.meshes.at(0).primitives.at(0);
  EXPECT_EQ(testing::gltfFloats(model, primitive.attributes.at("POSITION")), mesh.positions);
  ASSERT_EQ(model.nodes.size(), 2u);
  ASSERT_EQ(model.scenes.at(0).nodes, std::vector<int>{1});
  EXPECT_EQ(model.nodes[1].children, std::vector<int>{0});
  EXPECT_EQ(model.nodes[0].mesh, 0);
  const BoundingBox box = boundingBox(mesh.positions.data(), mesh.vertexCount());
  const std::vector<double>& centre = model.nodes[1].translation;
  ASSERT_EQ(centre.size(), 3u);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(centre[axis], 0.5 * (box.min[axis] + box.max[axis]), 1e-4);
    EXPECT_EQ(model.nodes[0].translation.at(axis), -centre[axis]);
  }

  ASSERT_EQ(model.animations.size(), 1u);
  const tinygltf::Animation& animation = model.animations[0];
  ASSERT_EQ(animation.channels.size(), 1u);
  EXPECT_EQ(animation.channels[0].target_node, 1);
  EXPECT_EQ(animation.channels[0].target_path, "rotation");
  const tinygltf::AnimationSampler& sampler = animation.samplers.at(0);
  EXPECT_EQ(sampler.interpolation, "LINEAR");
  const std::vector<float> times = testing::gltfFloats(model, sampler.input);
  const std::vector<float> rotations = testing::gltfFloats(model, sampler.output);
  ASSERT_EQ(rotations.size(), 4 * times.size());
  EXPECT_EQ(times.front(), 0.0f);
  EXPECT_EQ(times.back(), 8.0f);
  // Where a vertex 1 unit in front of the centre (+z) goes at each key: round the y axis, a quarter turn per
  // quarter of the time, back where it started after one turn.
  for (size_t k = 0; k < times.size(); ++k) {
    const std::vector<float> q(rotations.begin() + static_cast<std::ptrdiff_t>(4 * k),
                               rotations.begin() + static_cast<std::ptrdiff_t>(4 * k + 4));
    const double angle = 2.0 * std::acos(-1.0) * times[k] / 8.0;
    const std::array<double, 3> front = rotated(q, {0.0, 0.0, 1.0});
    EXPECT_NEAR(front[0], std::sin(angle), 1e-6) << "key " << k;
    EXPECT_NEAR(front[1], 0.0, 1e-6) << "key " << k;
    EXPECT_NEAR(front[2], std::cos(angle), 1e-6) << "key " << k;
    if (k > 0) {
      // Neighbouring keys a quarter turn apart, so a slerp between them cannot take the other way round.
      const double dot = q[0] * rotations[4 * k - 4] + q[1] * rotations[4 * k - 3] + q[2] * rotations[4 * k - 2] +
                         q[3] * rotations[4 * k - 1];
      EXPECT_NEAR(dot, std::cos(std::acos(-1.0) / 4.0), 1e-6);
    }
  }
  EXPECT_THROW(writeTurntableGltf(path("still.glb"), mesh, 0.0f), std::runtime_error);
  EXPECT_FALSE(fs::exists(path("still.glb")));
  testing::expectValidGltf(path("turn.glb"));
}

// The Khronos validator: 0 errors and 0 warnings on each kind of file the exporters write.
TEST_F(GltfExportTest, KhronosValidatorPassesStaticHeatmapGlb) {
  exportMesh(path("face.glb"), sampleHeatmapMesh(), sampleInfo());
  testing::expectValidGltf(path("face.glb"));
}

TEST_F(GltfExportTest, KhronosValidatorPassesStaticGltfWithBin) {
  exportMesh(path("face.gltf"), sampleHeatmapMesh(), sampleInfo());
  testing::expectValidGltf(path("face.gltf"));
}

TEST_F(GltfExportTest, KhronosValidatorPassesThirtyFrameWalk) {
  writeMorphWalkGltf(path("walk.glb"), bundledWalk(30), sampleInfo());
  testing::expectValidGltf(path("walk.glb"));
}

TEST_F(GltfExportTest, KhronosValidatorHarnessReportsBrokenFiles) {
  // The harness must fail on a bad file, or the tests above would prove nothing.
  exportMesh(path("face.gltf"), sampleHeatmapMesh(), sampleInfo());
  fs::resize_file(path("face.bin"), fs::file_size(path("face.bin")) / 2);
  const testing::ValidatorRun truncated = testing::runGltfValidator(path("face.gltf"));
  EXPECT_EQ(truncated.status, 1) << truncated.output;
  EXPECT_NE(truncated.output.find("error"), std::string::npos) << truncated.output;
  std::ofstream(path("junk.glb")) << "glTF but not really";
  EXPECT_NE(testing::runGltfValidator(path("junk.glb")).status, 0);
}

}  // namespace
}  // namespace n3dmm
