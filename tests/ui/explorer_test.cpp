// The explorer's state and operations on the bundled default model, without a window.
#include "ui/explorer.h"

#include "model/data/dataset.h"
#include "model/geometry/mesh_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace n3dmm {
namespace {

const std::filesystem::path kModel = std::filesystem::path(N3DMM_SOURCE_DIR) / "resources" / "default-face-model.n3dmm";

double distance(const std::vector<float>& a, const std::vector<float>& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum);
}

class ExplorerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared_ = new Explorer();
    shared_->openModel(kModel);
  }
  static void TearDownTestSuite() {
    delete shared_;
    shared_ = nullptr;
  }
  void SetUp() override {
    // Every test starts from the freshly loaded state.
    explorer_.setModel(std::make_shared<MorphableModel>(shared_->model().checkpoint()), "default");
  }
  static Explorer* shared_;
  Explorer explorer_;
};
Explorer* ExplorerTest::shared_ = nullptr;

TEST_F(ExplorerTest, OpensAtTheMeanCodeAndDescribesTheModel) {
  ASSERT_TRUE(explorer_.hasModel());
  EXPECT_EQ(explorer_.latent().size(), 16);
  EXPECT_EQ(explorer_.latent().code(), explorer_.latent().gaussian().mean);
  bool sawVertices = false, sawData = false;
  for (const auto& [label, value] : explorer_.modelSummary()) {
    if (label == "vertices") {
      sawVertices = true;
      EXPECT_EQ(value, "6402");
    }
    if (label == "data") {
      // The folder of the machine the model was trained on ("out/default-data") shows as its name alone.
      sawData = true;
      EXPECT_EQ(value, "Neural3DMM folder default-data (train 5184, test 576, 6402 vertices)");
    }
  }
  EXPECT_TRUE(sawVertices);
  EXPECT_TRUE(sawData);
  EXPECT_GT(explorer_.samples().count(SampleSplit::Bundled), 0u);
}

TEST_F(ExplorerTest, SlidersMoveTheCodeInSigmaUnitsInBothBases) {
  explorer_.latent().setSliderValue(3, 2.0f);
  EXPECT_NEAR(explorer_.latent().sliderValue(3), 2.0f, 1e-4);
  const auto& g = explorer_.latent().gaussian();
  EXPECT_NEAR(explorer_.latent().code()[3], g.mean[3] + 2.0f * g.axisStd[3], 1e-4);
  EXPECT_NEAR(explorer_.latent().code()[2], g.mean[2], 1e-5);
  explorer_.latent().resetToMean();
  explorer_.latent().setSliderBasis(SliderBasis::Principal);
  explorer_.latent().setSliderValue(0, 1.0f);
  EXPECT_NEAR(distance(explorer_.latent().code(), g.mean), g.principalStd[0], 1e-3);
  EXPECT_NEAR(explorer_.latent().sliderValue(0), 1.0f, 1e-4);
  EXPECT_NEAR(explorer_.latent().sliderValue(1), 0.0f, 1e-4);
}

TEST_F(ExplorerTest, ResetAndRandomiseLeaveLockedSlidersAlone) {
  explorer_.latent().setSliderValue(1, 1.5f);
  explorer_.latent().setSliderValue(2, -2.0f);
  explorer_.latent().setLocked(2, true);
  explorer_.latent().resetToMean();
  EXPECT_NEAR(explorer_.latent().sliderValue(1), 0.0f, 1e-5);
  EXPECT_NEAR(explorer_.latent().sliderValue(2), -2.0f, 1e-4);
  explorer_.latent().randomiseSliders();
  EXPECT_NEAR(explorer_.latent().sliderValue(2), -2.0f, 1e-4);
  int moved = 0;
  for (int i = 0; i < explorer_.latent().size(); ++i) {
    EXPECT_LE(std::abs(explorer_.latent().sliderValue(i)), explorer_.latent().sliderRange() + 1e-4f);
    moved += std::abs(explorer_.latent().sliderValue(i)) > 1e-3f;
  }
  EXPECT_GE(moved, 10);
}

TEST_F(ExplorerTest, UndoAndRedoStepThroughFinishedEdits) {
  const std::vector<float> start = explorer_.latent().code();
  explorer_.latent().setSliderValue(0, 0.5f);
  explorer_.latent().setSliderValue(0, 1.0f);  // one drag, many frames
  explorer_.latent().commitEdit();
  const std::vector<float> afterDrag = explorer_.latent().code();
  explorer_.latent().resetToMean();
  explorer_.latent().setSliderValue(5, -1.0f);
  explorer_.latent().commitEdit();
  const std::vector<float> last = explorer_.latent().code();
  explorer_.latent().undo();
  EXPECT_EQ(explorer_.latent().code(), start);  // reset brought the mean back, which equals start
  explorer_.latent().undo();
  EXPECT_EQ(explorer_.latent().code(), afterDrag);
  explorer_.latent().undo();
  EXPECT_EQ(explorer_.latent().code(), start);
  EXPECT_FALSE(explorer_.latent().canUndo());
  explorer_.latent().redo();
  explorer_.latent().redo();
  explorer_.latent().redo();
  EXPECT_EQ(explorer_.latent().code(), last);
  EXPECT_FALSE(explorer_.latent().canRedo());
}

TEST_F(ExplorerTest, AttributeSlidersReadTheSelectedHeadAndMoveTheCodeToTheValueSet) {
  const std::vector<SemanticDirection>& directions = explorer_.semantic().directions();
  ASSERT_EQ(directions.size(), 35u);
  const auto indexOf = [&](const std::string& name) {
    for (size_t i = 0; i < directions.size(); ++i) {
      if (directions[i].name == name) return i;
    }
    ADD_FAILURE() << name;
    return size_t{0};
  };
  const size_t jaw = indexOf("jaw_open_deg"), gaze = indexOf("gaze_yaw_deg"), nose = indexOf("nose_bridge_mm");
  // Each bundled test head reads close to its recorded jaw opening (the codes determine it, r2 0.99).
  for (size_t i = 0; i < explorer_.samples().count(SampleSplit::Bundled); ++i) {
    const SampleRef sample{SampleSplit::Bundled, i};
    explorer_.samples().select(sample);
    float recorded = NAN;
    for (const auto& [name, value] : explorer_.samples().attributes(sample)) {
      if (name == "jaw_open_deg") recorded = value;
    }
    EXPECT_NEAR(explorer_.semantic().value(jaw), recorded, 2.0f) << explorer_.samples().label(sample);
  }
  // Opening the jaw to its largest training value: the slider reads what it was set to, and attributes the
  // jaw does not drive stay near where they were.
  explorer_.latent().resetToMean();
  const float gazeBefore = explorer_.semantic().value(gaze), noseBefore = explorer_.semantic().value(nose);
  explorer_.semantic().setValue(jaw, directions[jaw].high);
  EXPECT_NEAR(explorer_.semantic().value(jaw), directions[jaw].high, 1e-3f);
  EXPECT_NEAR(explorer_.semantic().value(gaze), gazeBefore, 0.05f * (directions[gaze].high - directions[gaze].low));
  EXPECT_NEAR(explorer_.semantic().value(nose), noseBefore, 0.1f * (directions[nose].high - directions[nose].low));
}

TEST_F(ExplorerTest, AxisSlidersThatTogetherLeaveTheTrainingCodesAreReported) {
  // At the mean the code is at the centre; each slider alone within +-3 sigma.
  EXPECT_NEAR(explorer_.latent().codeDistance().mahalanobis, 0.0f, 1e-4f);
  // The two most correlated axes pushed against their correlation, 2.5 sigma each: no axis slider is beyond
  // 3 sigma, yet a principal direction is.
  const LatentGaussian& g = explorer_.latent().gaussian();
  const int d = explorer_.latent().size();
  int first = 0, second = 1;
  float strongest = 0;
  for (int i = 0; i < d; ++i) {
    for (int j = i + 1; j < d; ++j) {
      const float correlation = g.covariance[i * d + j] / (g.axisStd[i] * g.axisStd[j]);
      if (std::fabs(correlation) > std::fabs(strongest)) {
        strongest = correlation;
        first = i;
        second = j;
      }
    }
  }
  explorer_.latent().setSliderValue(first, 2.5f);
  explorer_.latent().setSliderValue(second, strongest > 0 ? -2.5f : 2.5f);
  const LatentEditor::CodeDistance distance = explorer_.latent().codeDistance();
  EXPECT_GT(std::fabs(distance.furthestSigma), 3.0f);
  EXPECT_GE(distance.mahalanobis, std::fabs(distance.furthestSigma) - 1e-3f);
  explorer_.latent().setSliderBasis(SliderBasis::Principal);
  EXPECT_NEAR(explorer_.latent().sliderValue(distance.furthestPrincipal), distance.furthestSigma, 1e-3f);
}

TEST_F(ExplorerTest, CodeTextRoundTripsAndBadTextKeepsTheCode) {
  explorer_.latent().setSliderValue(4, 1.25f);
  const std::vector<float> code = explorer_.latent().code();
  const std::string text = explorer_.latent().codeText();
  explorer_.latent().resetToMean();
  explorer_.latent().setCodeText(text);
  EXPECT_EQ(explorer_.latent().code(), code);
  EXPECT_THROW(explorer_.latent().setCodeText("1, 2, 3"), std::runtime_error);
  EXPECT_THROW(explorer_.latent().setCodeText("nonsense"), std::runtime_error);
  EXPECT_EQ(explorer_.latent().code(), code);
}

TEST_F(ExplorerTest, SelectingASampleLoadsItsCodeAndReconstructions) {
  explorer_.samples().select({SampleSplit::Bundled, 2});
  EXPECT_EQ(explorer_.latent().code(), explorer_.samples().code({SampleSplit::Bundled, 2}));
  explorer_.viewSet().setViewMode(ViewMode::SideBySide);
  const std::vector<MeshView>& views = explorer_.viewSet().views();
  ASSERT_EQ(views.size(), 3u);
  EXPECT_TRUE(views[0].errors.empty());
  ASSERT_EQ(views[1].errors.size(), 6402u);
  ASSERT_EQ(views[2].errors.size(), 6402u);
  double network = 0, pca = 0;
  for (size_t v = 0; v < 6402; ++v) network += views[2].errors[v], pca += views[1].errors[v];
  network /= 6402, pca /= 6402;
  // Reconstruction errors of a held-out face: well under a millimetre for both, never zero.
  EXPECT_GT(network, 0.01);
  EXPECT_LT(network, 3.0);
  EXPECT_GT(pca, 0.01);
  EXPECT_LT(pca, 3.0);
  // One colour range for every view, reaching the largest error shown.
  float largest = 0;
  for (const MeshView& view : views) {
    for (float e : view.errors) largest = std::max(largest, e);
  }
  EXPECT_FLOAT_EQ(explorer_.viewSet().heatmapRange().second, largest);
  // Each view carries its own mean and largest error, for the readouts under the view settings.
  EXPECT_NEAR(views[2].meanError, network, 1e-5);
  EXPECT_NEAR(views[1].meanError, pca, 1e-5);
  EXPECT_EQ(std::max(views[1].largestError, views[2].largestError), largest);
  EXPECT_EQ(views[0].meanError, 0.0f);
  EXPECT_THROW(explorer_.samples().select({SampleSplit::Test, 0}), std::runtime_error);  // no dataset open
}

// Once the sliders leave the selected mesh's code (an edit, an interpolation, an analogy, a sample), the
// decoded code is no reconstruction of it: side by side keeps the network's reconstruction in its column
// and shows the code beside it without errors; the heatmap view shows the code uncoloured.
TEST_F(ExplorerTest, ACodeMovedAwayFromTheSelectionIsNotShownAsItsReconstruction) {
  explorer_.viewSet().setViewMode(ViewMode::SideBySide);
  explorer_.samples().select({SampleSplit::Bundled, 2});
  const std::vector<float> networkErrors = explorer_.viewSet().views()[2].errors;
  const std::vector<float> networkPositions = explorer_.viewSet().views()[2].positions;
  explorer_.operations().interpolation().from = SampleRef{SampleSplit::Bundled, 0};
  explorer_.operations().interpolation().to = SampleRef{SampleSplit::Bundled, 5};
  explorer_.operations().setInterpolationAlpha(0.5f, true);
  {
    const std::vector<MeshView>& views = explorer_.viewSet().views();
    ASSERT_EQ(views.size(), 4u);
    EXPECT_EQ(views[2].title, "network");
    EXPECT_EQ(views[2].errors, networkErrors);
    EXPECT_EQ(views[2].positions, networkPositions);
    EXPECT_EQ(views[3].title, "current code (not the network's reconstruction of " +
                                  explorer_.samples().label({SampleSplit::Bundled, 2}) + ")");
    EXPECT_TRUE(views[3].errors.empty());
    EXPECT_TRUE(views[3].colours.empty());
    EXPECT_NE(views[3].positions, networkPositions);
  }
  explorer_.viewSet().setViewMode(ViewMode::Heatmap);
  ASSERT_EQ(explorer_.viewSet().views().size(), 1u);
  EXPECT_TRUE(explorer_.viewSet().views()[0].errors.empty());
  EXPECT_NE(explorer_.viewSet().views()[0].title.find("not the network's reconstruction"), std::string::npos);

  // Picking the mesh again brings its code back, and the network view its errors.
  explorer_.samples().select({SampleSplit::Bundled, 2});
  ASSERT_EQ(explorer_.viewSet().views().size(), 1u);
  EXPECT_EQ(explorer_.viewSet().views()[0].title, "network");
  EXPECT_EQ(explorer_.viewSet().views()[0].errors, networkErrors);
  explorer_.viewSet().setViewMode(ViewMode::SideBySide);
  EXPECT_EQ(explorer_.viewSet().views().size(), 3u);
}

TEST_F(ExplorerTest, ChangingTheCodeChangesTheDecodedMesh) {
  const std::vector<float> before = explorer_.viewSet().views().front().positions;
  const uint64_t version = explorer_.viewSet().viewsVersion();
  explorer_.viewSet().views();
  EXPECT_EQ(explorer_.viewSet().viewsVersion(), version);  // nothing changed, nothing decoded
  explorer_.latent().setSliderValue(0, 3.0f);
  const std::vector<float> after = explorer_.viewSet().views().front().positions;
  EXPECT_GT(explorer_.viewSet().viewsVersion(), version);
  EXPECT_GT(distance(before, after), 1.0);
}

TEST_F(ExplorerTest, InterpolationAnalogyAndSampling) {
  const SampleRef a{SampleSplit::Bundled, 0}, b{SampleSplit::Bundled, 1}, c{SampleSplit::Bundled, 2};
  SampleLibrary& samples = explorer_.samples();
  const std::vector<float> za = samples.code(a), zb = samples.code(b), zc = samples.code(c);
  explorer_.operations().interpolation().from = a;
  explorer_.operations().interpolation().to = b;
  explorer_.operations().setInterpolationAlpha(0.25f, true);
  const std::vector<float>& code = explorer_.latent().code();
  for (size_t i = 0; i < za.size(); ++i) EXPECT_NEAR(code[i], za[i] + 0.25f * (zb[i] - za[i]), 1e-5);
  explorer_.operations().setInterpolationAlpha(-1.5f, true);  // extrapolation
  for (size_t i = 0; i < za.size(); ++i) EXPECT_NEAR(code[i], za[i] - 1.5f * (zb[i] - za[i]), 1e-4);
  explorer_.operations().analogy().a = a;
  explorer_.operations().analogy().b = b;
  EXPECT_EQ(explorer_.operations().analogyMissing(), "choose mesh C");
  explorer_.operations().analogy().c = c;
  explorer_.operations().applyAnalogy();
  for (size_t i = 0; i < za.size(); ++i) EXPECT_NEAR(explorer_.latent().code()[i], zc[i] + zb[i] - za[i], 1e-4);
  explorer_.operations().sampleFromPrior(1.0f);
  const std::vector<float> sampled = explorer_.latent().code();
  explorer_.operations().sampleFromPrior(1.0f);
  EXPECT_NE(sampled, explorer_.latent().code());
  explorer_.operations().interpolation().playing = true;
  explorer_.operations().setInterpolationAlpha(0.0f, false);
  explorer_.operations().advanceInterpolation(0.5);
  EXPECT_GT(explorer_.operations().interpolation().alpha, 0.0f);
}

TEST_F(ExplorerTest, TheMixtureButtonDrawsCodesNearTheBundledModelsTrainingCodes) {
  // The bundled model carries a mixture of its training codes; its draws land near its components, where
  // the one Gaussian's draws land between the clusters of subjects and expressions.
  ASSERT_EQ(explorer_.operations().mixtureComponents(), 64);
  const LatentMixture& mixture = *explorer_.model().checkpoint().autoencoder->latentMixture;
  const torch::Tensor means = mixture.means.to(torch::kFloat32);
  double mixtureDistance = 0, gaussianDistance = 0;
  constexpr int kDraws = 200;
  for (int draw = 0; draw < kDraws; ++draw) {
    explorer_.operations().sampleFromMixture(1.0f);
    const torch::Tensor code = torch::tensor(explorer_.latent().code()).unsqueeze(0);
    mixtureDistance += torch::cdist(code, means).min().item<double>();
    explorer_.operations().sampleFromPrior(1.0f);
    gaussianDistance += torch::cdist(torch::tensor(explorer_.latent().code()).unsqueeze(0), means).min().item<double>();
  }
  std::printf("[ mixture ] mean distance of a draw to the nearest component mean: mixture %.3f, Gaussian %.3f\n",
              mixtureDistance / kDraws, gaussianDistance / kDraws);
  EXPECT_LT(mixtureDistance, 0.7 * gaussianDistance);
  const std::vector<float> last = explorer_.latent().code();
  explorer_.operations().sampleFromMixture(0.5f);
  EXPECT_NE(explorer_.latent().code(), last);
}

TEST_F(ExplorerTest, AFailedLoadKeepsTheCurrentModelAndCode) {
  explorer_.latent().setSliderValue(0, 1.0f);
  const std::vector<float> code = explorer_.latent().code();
  const std::filesystem::path bad = std::filesystem::temp_directory_path() / "n3dmm-explorer-test-bad.n3dmm";
  { std::ofstream(bad) << "not a model"; }
  EXPECT_THROW(explorer_.openModel(bad), std::runtime_error);
  EXPECT_THROW(explorer_.openModel("/nonexistent/model.n3dmm"), std::runtime_error);
  std::filesystem::remove(bad);
  ASSERT_TRUE(explorer_.hasModel());
  EXPECT_EQ(explorer_.latent().code(), code);
}

TEST_F(ExplorerTest, HeatmapOfTheTestMeanUsesTheChosenColourMap) {
  explorer_.viewSet().setViewMode(ViewMode::Heatmap);
  explorer_.viewSet().heatmap().source = HeatmapSource::TestMean;
  explorer_.viewSet().heatmap().colourMap = ColourMap::Magma;
  explorer_.viewSet().heatmap().automaticRange = false;
  explorer_.viewSet().heatmap().low = 0.0f;
  explorer_.viewSet().heatmap().high = 1.0f;
  explorer_.viewSet().heatmapChanged();
  const std::vector<MeshView>& views = explorer_.viewSet().views();
  ASSERT_EQ(views.size(), 1u);
  ASSERT_EQ(views[0].colours.size(), 6402u * 3);
  for (size_t v = 0; v < 6402; v += 97) {
    const auto expected = colourAt(ColourMap::Magma, std::min(1.0f, views[0].errors[v]));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(views[0].colours[3 * v + c], expected[c], 1e-5);
  }
  EXPECT_EQ(explorer_.viewSet().meanTestError(Reconstructor::Network), views[0].errors);
}

TEST(SampleRefTest, ParsesAndFormats) {
  EXPECT_EQ(formatSampleRef(parseSampleRef("test:12")), "test:12");
  EXPECT_EQ(parseSampleRef("train:3").split, SampleSplit::Train);
  EXPECT_EQ(parseSampleRef("sample:4").split, SampleSplit::Bundled);
  for (const char* bad : {"test", "test:", "test:-1", "valid:2", "test:1x", ""}) {
    EXPECT_THROW(parseSampleRef(bad), std::runtime_error) << bad;
  }
  EXPECT_EQ(parseViewMode("side-by-side"), ViewMode::SideBySide);
  EXPECT_THROW(parseViewMode("wire"), std::runtime_error);
}

}  // namespace
}  // namespace n3dmm

namespace n3dmm {
namespace {

TEST_F(ExplorerTest, ExportsTheDecodedMeshTheHeatmapAndTheInterpolationWalk) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / "n3dmm-explorer-export-test";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  explorer_.latent().setSliderValue(1, 1.5f);
  explorer_.exporter().exportCurrentMesh(folder / "decoded.obj", {});
  const Mesh decoded = readMesh(folder / "decoded.obj");
  const std::vector<float> expected = explorer_.model().decode(explorer_.latent().code().data(), 1);
  ASSERT_EQ(decoded.positions.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_NEAR(decoded.positions[i], expected[i], 1e-4);
  EXPECT_EQ(decoded.triangles, explorer_.model().checkpoint().templateMesh.triangles);

  // In the shaded view there is no heatmap to export: a clear refusal and no file.
  MeshExportChoice heatmap;
  heatmap.withHeatmap = true;
  EXPECT_THROW(explorer_.exporter().exportCurrentMesh(folder / "heatmap.ply", heatmap), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(folder / "heatmap.ply"));
  explorer_.viewSet().setViewMode(ViewMode::Heatmap);
  explorer_.samples().select({SampleSplit::Bundled, 2});
  explorer_.exporter().exportCurrentMesh(folder / "heatmap.ply", heatmap);
  EXPECT_GT(std::filesystem::file_size(folder / "heatmap.ply"), 6402u * 16u);

  // No ends yet.
  EXPECT_THROW(explorer_.exporter().exportInterpolationWalk(folder / "walk.glb", 10), std::runtime_error);
  explorer_.operations().interpolation().from = SampleRef{SampleSplit::Bundled, 0};
  explorer_.operations().interpolation().to = SampleRef{SampleSplit::Bundled, 3};
  explorer_.exporter().exportInterpolationWalk(folder / "walk.glb", 10);
  // Ten frames of 6402 positions and normals as deltas, plus the base mesh: well over 10 x 6402 x 24 bytes.
  EXPECT_GT(std::filesystem::file_size(folder / "walk.glb"), 10u * 6402u * 24u);
  EXPECT_THROW(explorer_.exporter().exportCurrentMesh(folder / "mesh.stl", {}), std::runtime_error);
  // The decoded mesh on a turntable: glTF only.
  MeshExportChoice turntable;
  turntable.turntableSeconds = 5.0f;
  explorer_.exporter().exportCurrentMesh(folder / "turntable.glb", turntable);
  EXPECT_GT(std::filesystem::file_size(folder / "turntable.glb"), 6402u * 24u);
  EXPECT_THROW(explorer_.exporter().exportCurrentMesh(folder / "turntable.ply", turntable), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(folder / "turntable.ply"));
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace n3dmm

namespace n3dmm {
namespace {

// A dataset folder in the Neural3DMM layout whose template is `mesh`, with two copies of it as each split.
std::filesystem::path writeDatasetOf(const Mesh& mesh, const std::string& name) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / ("n3dmm-explorer-test-" + name);
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  MeshSet set;
  set.positions = mesh.positions;
  set.positions.insert(set.positions.end(), mesh.positions.begin(), mesh.positions.end());
  set.labels = {"a", "b"};
  set.count = 2;
  writeNeural3dmmDataset(folder, mesh, {}, set, set);
  return folder;
}

TEST_F(ExplorerTest, ADatasetOfAnotherTopologyIsRefusedAndTheModelStays) {
  const std::vector<float> code = explorer_.latent().code();
  // Another vertex count: a single triangle.
  Mesh triangle;
  triangle.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  triangle.triangles = {{0, 1, 2}};
  const std::filesystem::path small = writeDatasetOf(triangle, "triangle");
  DatasetSource smallSource;
  smallSource.directory = small;
  const size_t vertices = explorer_.model().checkpoint().templateMesh.vertexCount();
  try {
    explorer_.openDataset(smallSource);
    ADD_FAILURE() << "a 3-vertex dataset opened for a " << vertices << "-vertex model";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind("dataset ", 0), 0u) << message;
    EXPECT_NE(message.find(": expected " + std::to_string(vertices) + " vertices (the model's template), found 3"),
              std::string::npos)
        << message;
  }
  // The model's vertex count, one face wound the other way.
  Mesh rewound = explorer_.model().checkpoint().templateMesh;
  std::swap(rewound.triangles[5][1], rewound.triangles[5][2]);
  const std::filesystem::path other = writeDatasetOf(rewound, "rewound");
  DatasetSource otherSource;
  otherSource.directory = other;
  try {
    explorer_.openDataset(otherSource);
    ADD_FAILURE() << "a dataset with other faces opened";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(": its template's faces differ from the model's (not the same topology)"),
              std::string::npos)
        << error.what();
  }
  EXPECT_TRUE(explorer_.hasModel());
  EXPECT_EQ(explorer_.latent().code(), code);

  // Without a model there is no topology to check a dataset against.
  Explorer empty;
  try {
    empty.openDataset(smallSource);
    ADD_FAILURE() << "a dataset opened without a model";
  } catch (const std::runtime_error& error) {
    EXPECT_STREQ(error.what(), "open a model before a dataset");
  }
  std::filesystem::remove_all(small);
  std::filesystem::remove_all(other);
}

}  // namespace
}  // namespace n3dmm
