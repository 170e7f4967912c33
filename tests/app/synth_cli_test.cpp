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
