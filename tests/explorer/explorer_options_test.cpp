// The explorer's command line: every bad value is refused with a message naming the option and the
// expectation (the program prints it and exits 1; ExplorerCommandLineGLTest runs the binary).
#include "app/explorer/explorer_options.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace n3dmm {
namespace {

std::string refusal(std::vector<const char*> arguments) {
  arguments.insert(arguments.begin(), "n3dmm-explorer");
  try {
    parseExplorerOptions(static_cast<int>(arguments.size()), arguments.data());
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "(accepted)";
}

TEST(ExplorerOptionsTest, BadValuesAreRefusedNamingTheOptionAndTheExpectation) {
  EXPECT_EQ(refusal({"--view", "wireframe"}), "--view: expected shaded, heatmap or side-by-side, got 'wireframe'");
  EXPECT_EQ(refusal({"--frames", "0"}), "--frames: expected an integer in [1, 1000000], got '0'");
  EXPECT_EQ(refusal({"--frames", "3x"}), "--frames: expected an integer in [1, 1000000], got '3x'");
  EXPECT_EQ(refusal({"--width", "100"}), "--width: expected an integer in [320, 8192], got '100'");
  EXPECT_EQ(refusal({"--height", "99999"}), "--height: expected an integer in [240, 8192], got '99999'");
  EXPECT_EQ(refusal({"--msaa", "32"}), "--msaa: expected an integer in [0, 16], got '32'");
  EXPECT_EQ(refusal({"--drag-triangles", "-1"}), "--drag-triangles: expected an integer in [0, 100000000], got '-1'");
  EXPECT_EQ(refusal({"--bench-idle", "0"}), "--bench-idle: expected an integer in [1, 86400], got '0'");
  EXPECT_EQ(refusal({"--z"}), "--z needs a value (see --help)");
  EXPECT_EQ(refusal({"--bogus"}), "unknown option '--bogus' (see --help)");
  EXPECT_EQ(refusal({"a.n3dmm", "b.n3dmm"}), "one model file at a time: 'a.n3dmm' and 'b.n3dmm'");
  EXPECT_EQ(refusal({"--bench-frames", "10", "--bench-idle", "5"}),
            "--bench-frames and --bench-idle: one benchmark at a time");
  EXPECT_EQ(refusal({"--bench-training", "default"}), "--bench-training needs --bench-frames or --bench-idle");
  EXPECT_EQ(refusal({"--ui-scale", "8"}), "--ui-scale: expected a number from 0.5 to 4, got '8'");
  EXPECT_EQ(refusal({"--ui-scale", "1.5x"}), "--ui-scale: expected a number from 0.5 to 4, got '1.5x'");
}

TEST(ExplorerOptionsTest, GoodValuesAreKept) {
  const std::vector<const char*> arguments = {"n3dmm-explorer", "m.n3dmm", "--view", "side-by-side", "--sample",
                                              "bundled:2", "--bench-idle", "30", "--bench-training", "default",
                                              "--width", "1280", "--msaa", "0", "--ui-scale", "1.75",
                                              "--camera-view", "left profile", "--drag-triangles", "0"};
  const ExplorerOptions options = parseExplorerOptions(static_cast<int>(arguments.size()), arguments.data());
  EXPECT_EQ(options.model, "m.n3dmm");
  EXPECT_EQ(options.view, "side-by-side");
  EXPECT_EQ(options.sample, "bundled:2");
  EXPECT_EQ(options.benchIdleSeconds, 30);
  EXPECT_EQ(options.benchTraining, "default");
  EXPECT_EQ(options.width, 1280);
  EXPECT_EQ(options.msaa, 0);
  EXPECT_EQ(options.uiScale, 1.75f);
  EXPECT_EQ(options.cameraView, "left profile");
  EXPECT_EQ(options.dragTriangles, 0);
  EXPECT_EQ(ExplorerOptions().dragTriangles, 20000);
  EXPECT_TRUE(options.scripted());
}

}  // namespace
}  // namespace n3dmm
