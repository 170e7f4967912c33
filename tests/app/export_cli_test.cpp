// End-to-end tests of n3dmm export and export-walk on the bundled default model: real processes, files read
// back, the Khronos validator on what they write, and the refusals a user can run into.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "model/core/atomic_file.h"
#include "model/core/colour_map.h"
#include "model/data/dataset.h"
#include "model/geometry/mesh_io.h"
#include "model/format/checkpoint.h"
#include "model/inference/latent_space.h"
#include "tests/model/io/export_test_support.h"
#include "tests/app/cli_runner.h"
#include "tests/model/core/cpu_time.h"

namespace {

namespace fs = std::filesystem;

const std::string kModel = std::string(N3DMM_SOURCE_DIR) + "/resources/default-face-model.n3dmm";

using n3dmm::testing::Result;
using n3dmm::testing::run;

const n3dmm::Checkpoint& defaultCheckpoint() {
  static const n3dmm::Checkpoint checkpoint = n3dmm::loadCheckpoint(kModel);
  return checkpoint;
}

class ExportCliTest : public n3dmm::testing::CliFolderTest {
 protected:
  std::set<std::string> files() const {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(directory_)) names.insert(entry.path().filename().string());
    return names;
  }
};

TEST_F(ExportCliTest, ExportOfACodeEqualsDecodeAndEveryFormatReadsBack) {
  const std::string z = "0.5,-1,0.25,0,0,0,0,0,0,0,0,0,0,0,0,2";
  ASSERT_EQ(run("decode --model " + kModel + " --z " + z + " --out " + path("decoded.obj")).status, 0);
  const n3dmm::Mesh decoded = n3dmm::readMesh(path("decoded.obj"));
  for (const char* name : {"face.obj", "face.ply", "face.glb", "face.gltf"}) {
    const Result result = run("export --model " + kModel + " --z " + z + " --out " + path(name));
    ASSERT_EQ(result.status, 0) << result.output;
    EXPECT_NE(result.output.find("wrote " + path(name) + " (6402 vertices"), std::string::npos) << result.output;
    if (fs::path(name).extension() == ".obj" || fs::path(name).extension() == ".ply") {
      const n3dmm::Mesh mesh = n3dmm::readMesh(path(name));
      EXPECT_EQ(mesh.positions, decoded.positions) << name;
      EXPECT_EQ(mesh.triangles, defaultCheckpoint().templateMesh.triangles) << name;
    } else {
      const tinygltf::Model model = n3dmm::testing::loadGltf(path(name));
      ASSERT_EQ(model.meshes.size(), 1u);
      const tinygltf::Primitive& primitive = model.meshes[0].primitives.at(0);
      // glTF is in metres: the model's millimetres x 0.001.
      std::vector<float> metres = decoded.positions;
      for (float& value : metres) value = static_cast<float>(value * 0.001);
      EXPECT_EQ(n3dmm::testing::gltfFloats(model, primitive.attributes.at("POSITION")), metres) << name;
      EXPECT_EQ(primitive.attributes.count("COLOR_0"), 0u);
      EXPECT_EQ(model.asset.generator.rfind("n3dmm ", 0), 0u);
      EXPECT_EQ(model.asset.extras.Get("model").Get("dataset").IsString(), true);
      const std::vector<float> code = n3dmm::parseCode(model.asset.extras.Get("latent_code").Get<std::string>(), 16);
      EXPECT_EQ(code, n3dmm::parseCode(z, 16));
    }
  }
  EXPECT_EQ(files(), (std::set<std::string>{"decoded.obj", "face.obj", "face.ply", "face.glb", "face.gltf",
                                            "face.bin"}));
  n3dmm::testing::expectValidGltf(path("face.gltf"));
}

// Blender and every glTF viewer read glTF in metres: the bundled head (millimetres) must arrive head-sized.
TEST_F(ExportCliTest, GltfOfTheBundledHeadIsHeadSizedInMetresAndScaleOverridesIt) {
  const Result glb = run("export --model " + kModel + " --principal 0,0 --out " + path("head.glb"));
  ASSERT_EQ(glb.status, 0) << glb.output;
  EXPECT_NE(glb.output.find("scale 0.001 (data in mm, the file in metres"), std::string::npos) << glb.output;
  const tinygltf::Model model = n3dmm::testing::loadGltf(path("head.glb"));
  const tinygltf::Accessor& position = model.accessors.at(
      static_cast<size_t>(model.meshes.at(0).primitives.at(0).attributes.at("POSITION")));
  ASSERT_EQ(position.maxValues.size(), 3u);
  const double tall = position.maxValues[1] - position.minValues[1];
  std::printf("[ glTF ] the mean head is %.3f m tall, %.3f m wide, %.3f m deep\n", tall,
              position.maxValues[0] - position.minValues[0], position.maxValues[2] - position.minValues[2]);
  EXPECT_GE(tall, 0.1);
  EXPECT_LE(tall, 0.3);
  EXPECT_NE(model.asset.extras.Get("scale").Get<std::string>().find("metres"), std::string::npos);
  n3dmm::testing::expectValidGltf(path("head.glb"));

  // OBJ has no unit: it keeps the model's millimetres; --scale asks for any factor in any format.
  ASSERT_EQ(run("export --model " + kModel + " --principal 0,0 --out " + path("head.obj")).status, 0);
  const Result scaled = run("export --model " + kModel + " --principal 0,0 --scale 1 --out " + path("mm.glb"));
  ASSERT_EQ(scaled.status, 0) << scaled.output;
  const std::vector<float> obj = n3dmm::readMesh(path("head.obj")).positions;
  const tinygltf::Model millimetres = n3dmm::testing::loadGltf(path("mm.glb"));
  EXPECT_EQ(n3dmm::testing::gltfFloats(millimetres, millimetres.meshes.at(0).primitives.at(0).attributes.at("POSITION")),
            obj);
  const Result walk = run("export-walk --model " + kModel + " --sweep 0 --steps 3 --out " + path("walk.glb"));
  ASSERT_EQ(walk.status, 0) << walk.output;
  const tinygltf::Model walkModel = n3dmm::testing::loadGltf(path("walk.glb"));
  const tinygltf::Accessor& base = walkModel.accessors.at(
      static_cast<size_t>(walkModel.meshes.at(0).primitives.at(0).attributes.at("POSITION")));
  EXPECT_LE(base.maxValues[1] - base.minValues[1], 0.3) << "the walk is in metres too";
  n3dmm::testing::expectValidGltf(path("walk.glb"));

  // On a turntable: the same positions under a rotating node, and no turntable for a format without animation.
  const Result turning = run("export --model " + kModel + " --principal 0,0 --turntable 6 --out " + path("turn.glb"));
  ASSERT_EQ(turning.status, 0) << turning.output;
  EXPECT_NE(turning.output.find("one turn every 6 s"), std::string::npos) << turning.output;
  const tinygltf::Model turntable = n3dmm::testing::loadGltf(path("turn.glb"));
  EXPECT_EQ(n3dmm::testing::gltfFloats(turntable, turntable.meshes.at(0).primitives.at(0).attributes.at("POSITION")),
            n3dmm::testing::gltfFloats(model, model.meshes.at(0).primitives.at(0).attributes.at("POSITION")));
  ASSERT_EQ(turntable.animations.size(), 1u);
  EXPECT_EQ(turntable.animations[0].channels.at(0).target_path, "rotation");
  n3dmm::testing::expectValidGltf(path("turn.glb"));
  const Result objTurntable =
      run("export --model " + kModel + " --principal 0,0 --turntable 6 --out " + path("turn.obj"));
  EXPECT_EQ(objTurntable.status, 2);
  EXPECT_NE(objTurntable.output.find("--turntable: an animation needs glTF"), std::string::npos) << objTurntable.output;
  EXPECT_FALSE(fs::exists(path("turn.obj")));

  const Result zero = run("export --model " + kModel + " --principal 0,0 --scale 0 --out " + path("zero.glb"));
  EXPECT_NE(zero.status, 0);
  EXPECT_NE(zero.output.find("--scale"), std::string::npos) << zero.output;
  EXPECT_FALSE(fs::exists(path("zero.glb")));
}

TEST_F(ExportCliTest, BundledSampleWithErrorColoursWritesTheHeatmapAndTheRawErrors) {
  const Result ply = run("export --model " + kModel + " --sample bundled:3 --colors error --out " + path("heat.ply"));
  ASSERT_EQ(ply.status, 0) << ply.output;
  EXPECT_NE(ply.output.find("error colours (viridis, 0 to "), std::string::npos) << ply.output;
  const std::string bytes = n3dmm::readFileBytes(path("heat.ply"));
  const std::string header = bytes.substr(0, bytes.find("end_header"));
  EXPECT_NE(header.find("property uchar red"), std::string::npos);
  EXPECT_NE(header.find("property float quality"), std::string::npos);
  EXPECT_NE(header.find("comment source: bundled:3"), std::string::npos);

  const Result glb = run("export --model " + kModel +
                         " --sample bundled:3 --colors error --colour-map turbo --error-max 1.5 --out " +
                         path("heat.glb"));
  ASSERT_EQ(glb.status, 0) << glb.output;
  const tinygltf::Model model = n3dmm::testing::loadGltf(path("heat.glb"));
  const tinygltf::Primitive& primitive = model.meshes.at(0).primitives.at(0);
  ASSERT_EQ(primitive.attributes.count("COLOR_0"), 1u);
  ASSERT_EQ(primitive.attributes.count("_ERROR"), 1u);
  const std::vector<float> errors = n3dmm::testing::gltfFloats(model, primitive.attributes.at("_ERROR"));
  const std::vector<float> colours = n3dmm::testing::gltfFloats(model, primitive.attributes.at("COLOR_0"));
  for (size_t v = 0; v < errors.size(); v += 53) {
    const std::array<float, 3> srgb = n3dmm::colourAt(n3dmm::ColourMap::Turbo, errors[v] / 1.5f);
    for (size_t c = 0; c < 3; ++c) EXPECT_NEAR(colours[3 * v + c], n3dmm::srgbToLinear(srgb[c]), 1e-5f) << v;
  }
  EXPECT_EQ(model.asset.extras.Get("colour_map").Get<std::string>(), "turbo");
  EXPECT_EQ(model.asset.extras.Get("error_range").Get<std::string>(), "0,1.5");
  n3dmm::testing::expectValidGltf(path("heat.glb"));

  // --ground-truth writes the sample itself, coloured by the same errors.
  ASSERT_EQ(run("export --model " + kModel + " --sample bundled:3 --ground-truth --out " + path("truth.obj")).status, 0);
  const size_t v = defaultCheckpoint().templateMesh.vertexCount();
  const float* truth = defaultCheckpoint().sampleMeshes.mesh(3, v);
  EXPECT_EQ(n3dmm::readMesh(path("truth.obj")).positions, std::vector<float>(truth, truth + v * 3));
}

TEST_F(ExportCliTest, TestSampleFromADatasetEqualsTheSameMeshBundled) {
  // A dataset folder whose test split holds the bundled meshes: test:2 must export what bundled:2 does.
  const n3dmm::Checkpoint& checkpoint = defaultCheckpoint();
  n3dmm::writeNeural3dmmDataset(directory_ / "data", checkpoint.templateMesh, checkpoint.sampleAttributeNames,
                                checkpoint.sampleMeshes,
                                checkpoint.sampleMeshes);
  const Result fromData = run("export --model " + kModel + " --sample test:2 --data " + path("data") +
                              " --colors error --out " + path("test.ply"));
  ASSERT_EQ(fromData.status, 0) << fromData.output;
  ASSERT_EQ(run("export --model " + kModel + " --sample bundled:2 --colors error --out " + path("bundled.ply")).status,
            0);
  const std::string a = n3dmm::readFileBytes(path("test.ply")), b = n3dmm::readFileBytes(path("bundled.ply"));
  EXPECT_EQ(a.substr(a.find("end_header")), b.substr(b.find("end_header")));

  const Result outOfRange = run("export --model " + kModel + " --sample test:16 --data " + path("data") +
                                " --out " + path("x.obj"));
  EXPECT_EQ(outOfRange.status, 1);
  EXPECT_NE(outOfRange.output.find("has 16 meshes (indices 0 to 15)"), std::string::npos) << outOfRange.output;
}

TEST_F(ExportCliTest, RandomCodesAreDeterministicInTheSeed) {
  for (const char* name : {"a.glb", "b.glb"}) {
    ASSERT_EQ(run("export --model " + kModel + " --random --seed 7 --out " + path(name)).status, 0);
  }
  ASSERT_EQ(run("export --model " + kModel + " --random --seed 8 --out " + path("c.glb")).status, 0);
  EXPECT_EQ(n3dmm::readFileBytes(path("a.glb")), n3dmm::readFileBytes(path("b.glb")));
  EXPECT_NE(n3dmm::readFileBytes(path("a.glb")), n3dmm::readFileBytes(path("c.glb")));
}

// The principal modes of the training codes: S = 0 is the mean face on every direction, +-S move it apart,
// and the code is the mean plus S standard deviations along direction K.
TEST_F(ExportCliTest, PrincipalDirectionsStartAtTheMeanFace) {
  const auto exported = [&](const std::string& principal, const std::string& name) {
    const Result result = run("export --model " + kModel + " --principal " + principal + " --out " + path(name));
    EXPECT_EQ(result.status, 0) << result.output;
    return n3dmm::readMesh(path(name)).positions;
  };
  const std::vector<float> mean = exported("0,0", "mean.obj"), alsoMean = exported("5,0", "mean5.obj");
  const std::vector<float> plus = exported("0,3", "plus.obj"), minus = exported("0,-3", "minus.obj");
  EXPECT_EQ(mean, alsoMean);
  const n3dmm::LatentGaussian gaussian =
      n3dmm::LatentGaussian::fromStatistics(defaultCheckpoint().autoencoder->latentStatistics);
  std::string code;
  for (size_t i = 0; i < gaussian.mean.size(); ++i) code += (i ? "," : "") + std::to_string(gaussian.mean[i]);
  const Result decoded = run("export --model " + kModel + " --z " + code + " --out " + path("z.obj"));
  ASSERT_EQ(decoded.status, 0) << decoded.output;
  const std::vector<float> fromZ = n3dmm::readMesh(path("z.obj")).positions;
  ASSERT_EQ(fromZ.size(), mean.size());
  double largestMove = 0, largestRounding = 0;
  for (size_t i = 0; i < mean.size(); ++i) {
    largestMove = std::max(largestMove, static_cast<double>(std::abs(plus[i] - minus[i])));
    largestRounding = std::max(largestRounding, static_cast<double>(std::abs(fromZ[i] - mean[i])));
  }
  EXPECT_GT(largestMove, 1.0);       // mm: the largest mode moves the face visibly
  EXPECT_LT(largestRounding, 1e-2);  // the mean code printed with 6 digits decodes to the same face
  for (const char* bad : {"16,1", "0", "a,1", "0,x", "-1,2", "0,nan"}) {
    const Result refused = run("export --model " + kModel + " --principal " + bad + " --out " + path("bad.obj"));
    EXPECT_EQ(refused.status, 2) << bad;
    EXPECT_NE(refused.output.find("--principal: expected K,S with K a direction from 0 to 15"), std::string::npos)
        << refused.output;
  }
}

TEST_F(ExportCliTest, RefusalsExplainWhatIsMissing) {
  const Result errorOfCode = run("export --model " + kModel + " --z 0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0 --colors error --out " +
                                 path("x.ply"));
  EXPECT_EQ(errorOfCode.status, 2);
  EXPECT_NE(errorOfCode.output.find("--colors error needs a ground truth"), std::string::npos) << errorOfCode.output;
  const Result errorOfRandom = run("export --model " + kModel + " --random --colors error --out " + path("x.ply"));
  EXPECT_EQ(errorOfRandom.status, 2);
  EXPECT_NE(errorOfRandom.output.find("ground truth"), std::string::npos) << errorOfRandom.output;
  const Result noData = run("export --model " + kModel + " --sample test:0 --out " + path("x.ply"));
  EXPECT_EQ(noData.status, 2);
  EXPECT_NE(noData.output.find("needs --data DIR"), std::string::npos) << noData.output;
  const Result twoSources = run("export --model " + kModel + " --random --sample bundled:0 --out " + path("x.ply"));
  EXPECT_EQ(twoSources.status, 2);
  EXPECT_NE(twoSources.output.find("exactly one of"), std::string::npos) << twoSources.output;
  const Result badFormat = run("export --model " + kModel + " --random --out " + path("x.stl"));
  EXPECT_EQ(badFormat.status, 2);
  EXPECT_NE(badFormat.output.find(".obj, .ply, .glb, .gltf"), std::string::npos) << badFormat.output;
  const Result badMap = run("export --model " + kModel + " --sample bundled:0 --colors error --colour-map jet --out " +
                            path("x.ply"));
  EXPECT_EQ(badMap.status, 2);
  EXPECT_NE(badMap.output.find("--colour-map"), std::string::npos) << badMap.output;
  const Result shortCode = run("export --model " + kModel + " --z 1,2,3 --out " + path("x.ply"));
  EXPECT_EQ(shortCode.status, 2);
  EXPECT_NE(shortCode.output.find("expected 16 values, found 3"), std::string::npos) << shortCode.output;
  const Result badSample = run("export --model " + kModel + " --sample bundled:99 --out " + path("x.ply"));
  EXPECT_EQ(badSample.status, 1);
  EXPECT_NE(badSample.output.find("bundled test set has 16 meshes"), std::string::npos) << badSample.output;

  const Result unwritable = run("export --model " + kModel + " --random --out " + path("no/such/folder/x.glb"));
  EXPECT_EQ(unwritable.status, 1);
  EXPECT_NE(unwritable.output.find(path("no/such/folder/x.glb")), std::string::npos) << unwritable.output;
  EXPECT_EQ(std::count(unwritable.output.begin(), unwritable.output.end(), '\n'), 1) << unwritable.output;
  EXPECT_TRUE(files().empty());
}

TEST_F(ExportCliTest, ThirtyFrameWalkIsSmallFastAndValid) {
  const double start = n3dmm::testing::childrenCpuSeconds();  // the command's CPU time, all its threads
  const Result walk = run("export-walk --model " + kModel + " --from bundled:0 --to bundled:5 --steps 30 --out " +
                          path("walk.glb"));
  const double seconds = n3dmm::testing::childrenCpuSeconds() - start;
  ASSERT_EQ(walk.status, 0) << walk.output;
  EXPECT_NE(walk.output.find("30 frames of 6402 vertices"), std::string::npos) << walk.output;
  EXPECT_LT(fs::file_size(path("walk.glb")), 10u * 1000 * 1000);
  // The whole process's CPU time, model loading included (load elsewhere does not inflate it); the
  // acceptance figure is under 1 s of wall time on an idle machine, so this bound only catches a gross
  // regression.
  EXPECT_LT(seconds, 5.0) << walk.output;
  const tinygltf::Model model = n3dmm::testing::loadGltf(path("walk.glb"));
  ASSERT_EQ(model.meshes.size(), 1u);
  EXPECT_EQ(model.meshes[0].primitives.at(0).targets.size(), 30u);
  EXPECT_EQ(model.meshes[0].extras.Get("targetNames").Get(29).Get<std::string>(), "alpha 1");
  ASSERT_EQ(model.animations.size(), 1u);
  EXPECT_EQ(model.asset.extras.Get("walk").Get<std::string>(), "interpolation from bundled:0 to bundled:5");
  // The base mesh is the walk's first frame: bundled:0's reconstruction, in metres (the OBJ keeps millimetres).
  ASSERT_EQ(run("export --model " + kModel + " --sample bundled:0 --out " + path("first.obj")).status, 0);
  const std::vector<float> base =
      n3dmm::testing::gltfFloats(model, model.meshes[0].primitives[0].attributes.at("POSITION"));
  const std::vector<float> first = n3dmm::readMesh(path("first.obj")).positions;
  ASSERT_EQ(base.size(), first.size());
  for (size_t i = 0; i < base.size(); ++i) ASSERT_NEAR(base[i], first[i] * 0.001f, 1e-7f) << i;
  n3dmm::testing::expectValidGltf(path("walk.glb"));
}

TEST_F(ExportCliTest, SliderSweepAsGltfWithBinAndCodesAsEndPoints) {
  const Result sweep = run("export-walk --model " + kModel +
                           " --sweep 2 --basis principal --range -2,2 --steps 9 --interpolation step --fps 24 --out " +
                           path("sweep.gltf"));
  ASSERT_EQ(sweep.status, 0) << sweep.output;
  EXPECT_EQ(files(), (std::set<std::string>{"sweep.gltf", "sweep.bin"}));
  const tinygltf::Model model = n3dmm::testing::loadGltf(path("sweep.gltf"));
  EXPECT_EQ(model.meshes.at(0).primitives.at(0).targets.size(), 9u);
  EXPECT_EQ(model.meshes[0].extras.Get("targetNames").Get(0).Get<std::string>(), "pc2 -2 sd");
  EXPECT_EQ(model.animations.at(0).samplers.at(0).interpolation, "STEP");
  n3dmm::testing::expectValidGltf(path("sweep.gltf"));

  const std::string zero = "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0";
  const Result codes = run("export-walk --model " + kModel + " --from " + zero + " --to bundled:1 --steps 2 --out " +
                           path("codes.glb"));
  ASSERT_EQ(codes.status, 0) << codes.output;
  const tinygltf::Model two = n3dmm::testing::loadGltf(path("codes.glb"));
  EXPECT_EQ(n3dmm::parseCode(two.asset.extras.Get("from_code").Get<std::string>(), 16),
            std::vector<float>(16, 0.0f));
}

TEST_F(ExportCliTest, WalkRefusals) {
  const Result obj = run("export-walk --model " + kModel + " --from bundled:0 --to bundled:1 --out " + path("w.obj"));
  EXPECT_EQ(obj.status, 2);
  EXPECT_NE(obj.output.find("expected .glb or .gltf"), std::string::npos) << obj.output;
  const Result both = run("export-walk --model " + kModel + " --from bundled:0 --to bundled:1 --sweep 0 --out " +
                          path("w.glb"));
  EXPECT_EQ(both.status, 2);
  EXPECT_NE(both.output.find("either --to B"), std::string::npos) << both.output;
  const Result oneStep = run("export-walk --model " + kModel + " --from bundled:0 --to bundled:1 --steps 1 --out " +
                             path("w.glb"));
  EXPECT_EQ(oneStep.status, 2);
  EXPECT_NE(oneStep.output.find("--steps"), std::string::npos) << oneStep.output;
  const Result badRange = run("export-walk --model " + kModel + " --sweep 0 --range 3 --out " + path("w.glb"));
  EXPECT_EQ(badRange.status, 2);
  EXPECT_NE(badRange.output.find("--range"), std::string::npos) << badRange.output;
  const Result badDimension = run("export-walk --model " + kModel + " --sweep 16 --out " + path("w.glb"));
  EXPECT_EQ(badDimension.status, 2);
  EXPECT_NE(badDimension.output.find("--sweep"), std::string::npos) << badDimension.output;
  const Result noData = run("export-walk --model " + kModel + " --from test:0 --to bundled:1 --out " + path("w.glb"));
  EXPECT_EQ(noData.status, 2);
  EXPECT_NE(noData.output.find("needs --data DIR"), std::string::npos) << noData.output;
  EXPECT_TRUE(files().empty());
}

}  // namespace
