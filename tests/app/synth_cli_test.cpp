// n3dmm synth end to end: both protocols' folders, their sizes, labels and the summary line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "model/data/dataset.h"
#include "tests/app/cli_runner.h"

namespace {

using n3dmm::testing::Result;
using n3dmm::testing::run;

using SynthCliTest = n3dmm::testing::CliFolderTest;

std::vector<std::string> lines(const std::string& file) {
  std::ifstream stream(file);
  std::vector<std::string> out;
  for (std::string line; std::getline(stream, line);) out.push_back(line);
  return out;
}

TEST_F(SynthCliTest, WritesTheInterpolationProtocolAndTheExtrapolationOneBesideIt) {
  const Result synth =
      run("synth --out " + path("heads") +
          " --subjects 2 --frames 10 --expressions eyebrow,mouth_open,mouth_side --held-out mouth_open");
  ASSERT_EQ(synth.status, 0) << synth.output;
  EXPECT_NE(synth.output.find("2 subjects x 3 expressions x 10 frames"), std::string::npos) << synth.output;
  EXPECT_NE(synth.output.find("interpolation 54 train / 6 test"), std::string::npos) << synth.output;
  EXPECT_NE(synth.output.find("extrapolation (mouth_open held out, in extrapolation/) 40 train / 20 test"),
            std::string::npos)
      << synth.output;

  for (const std::string folder : {"heads", "heads/extrapolation"}) {
    for (const char* file :
         {"template.obj", "train.npy", "test.npy", "train_attributes.npy", "test_attributes.npy",
          "attributes.txt", "train_labels.txt", "test_labels.txt", "units.txt"}) {
      EXPECT_TRUE(std::filesystem::exists(path(folder + "/" + file))) << folder << "/" << file;
    }
    EXPECT_EQ(lines(path(folder + "/units.txt")), std::vector<std::string>{"mm"});
  }
  const n3dmm::Dataset interpolation = n3dmm::loadDataset({path("heads"), {}, {}, {}, 10});
  const n3dmm::Dataset extrapolation = n3dmm::loadDataset({path("heads/extrapolation"), {}, {}, {}, 10});
  EXPECT_EQ(interpolation.train.count, 54u);
  EXPECT_EQ(interpolation.test.count, 6u);
  EXPECT_EQ(extrapolation.test.count, 20u);
  EXPECT_EQ(interpolation.templateMesh.triangles, extrapolation.templateMesh.triangles);
  EXPECT_EQ(interpolation.attributeNames, extrapolation.attributeNames);
  EXPECT_EQ(interpolation.attributeNames.front(), "head_width_mm");

  const std::vector<std::string> testLabels = lines(path("heads/test_labels.txt"));
  ASSERT_EQ(testLabels.size(), 6u);
  EXPECT_EQ(testLabels.front(), "subject01/eyebrow/frame009");
  for (const std::string& label : lines(path("heads/extrapolation/test_labels.txt"))) {
    EXPECT_NE(label.find("/mouth_open/"), std::string::npos) << label;
  }
  EXPECT_EQ(lines(path("heads/extrapolation/train_labels.txt")).size(), 40u);
}

// --subdivide: the same heads at 4x the triangles, every mesh still in correspondence with the template.
TEST_F(SynthCliTest, SubdividedHeadsKeepEveryMeshInCorrespondenceWithTheFinerTemplate) {
  const std::string common = " --subjects 1 --frames 10 --expressions eyebrow,mouth_open";
  ASSERT_EQ(run("synth --out " + path("coarse") + common).status, 0);
  const Result synth = run("synth --out " + path("fine") + common + " --subdivide 1");
  ASSERT_EQ(synth.status, 0) << synth.output;
  const n3dmm::Dataset coarse = n3dmm::loadDataset({path("coarse"), {}, {}, {}, 10});
  const n3dmm::Dataset fine = n3dmm::loadDataset({path("fine"), {}, {}, {}, 10});
  EXPECT_NE(synth.output.find(std::to_string(fine.vertexCount()) + " vertices"), std::string::npos) << synth.output;
  ASSERT_EQ(fine.templateMesh.triangles.size(), 4 * coarse.templateMesh.triangles.size());
  ASSERT_EQ(fine.train.count, coarse.train.count);
  ASSERT_EQ(fine.test.count, coarse.test.count);
  const size_t coarseCount = coarse.vertexCount(), fineCount = fine.vertexCount();
  // The first fine triangle of each coarse one is (a, midpoint ab, midpoint ca): check both midpoints in
  // the last training mesh, and that the original vertices are unchanged.
  const float* coarseMesh = coarse.train.mesh(coarse.train.count - 1, coarseCount);
  const float* fineMesh = fine.train.mesh(fine.train.count - 1, fineCount);
  for (size_t t = 0; t < coarse.templateMesh.triangles.size(); t += 97) {
    const auto& corners = coarse.templateMesh.triangles[t];
    const auto& first = fine.templateMesh.triangles[4 * t];
    for (int c = 0; c < 3; ++c) {
      const auto a = static_cast<size_t>(corners[0]), b = static_cast<size_t>(corners[1]);
      const auto last = static_cast<size_t>(corners[2]);
      EXPECT_EQ(fineMesh[3 * a + c], coarseMesh[3 * a + c]);
      EXPECT_NEAR(fineMesh[3 * static_cast<size_t>(first[1]) + c],
                  0.5f * (coarseMesh[3 * a + c] + coarseMesh[3 * b + c]), 1e-5f);
      EXPECT_NEAR(fineMesh[3 * static_cast<size_t>(first[2]) + c],
                  0.5f * (coarseMesh[3 * last + c] + coarseMesh[3 * a + c]), 1e-5f);
    }
  }
  EXPECT_NE(run("synth --out " + path("bad") + common + " --subdivide 9").status, 0);
}

TEST_F(SynthCliTest, RefusesAnUnknownExpressionOrTooFewFrames) {
  const Result unknown = run("synth --out " + path("bad") + " --held-out grin");
  EXPECT_NE(unknown.status, 0);
  EXPECT_NE(unknown.output.find("unknown expression 'grin'"), std::string::npos) << unknown.output;
  const Result frames = run("synth --out " + path("bad") + " --frames 4");
  EXPECT_NE(frames.status, 0);
  EXPECT_NE(frames.output.find("--frames"), std::string::npos) << frames.output;
  EXPECT_FALSE(std::filesystem::exists(path("bad/train.npy")));
}

}  // namespace
