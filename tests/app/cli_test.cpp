// End-to-end tests of the n3dmm command line: real processes, real files.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "model/data/dataset.h"
#include "model/geometry/mesh_io.h"
#include "tests/app/cli_runner.h"

namespace {

using n3dmm::testing::Result;
using n3dmm::testing::run;

using CliTest = n3dmm::testing::CliFolderTest;

TEST_F(CliTest, HelpAndVersion) {
  const Result overview = run("--help");
  EXPECT_EQ(overview.status, 0);
  for (const char* command : {"synth", "dataset", "hierarchy"}) {
    EXPECT_NE(overview.output.find(command), std::string::npos) << command;
    const Result help = run(std::string(command) + " --help");
    EXPECT_EQ(help.status, 0) << command;
    EXPECT_NE(help.output.find("Usage: n3dmm " + std::string(command)), std::string::npos);
  }
  const Result version = run("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_EQ(version.output.rfind("n3dmm ", 0), 0u);
}

TEST_F(CliTest, BadCommandLinesFailWithOneClearLine) {
  const Result unknown = run("frobnicate");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.output.find("unknown command 'frobnicate'"), std::string::npos);
  const Result badOption = run("hierarchy --template x.obj --factorz 4");
  EXPECT_EQ(badOption.status, 2);
  EXPECT_NE(badOption.output.find("unknown option --factorz"), std::string::npos);
  const Result badNumber = run("hierarchy --template x.obj --factors 4,zero");
  EXPECT_EQ(badNumber.status, 2);
  EXPECT_NE(badNumber.output.find("--factors"), std::string::npos);
  const Result missing = run("hierarchy --template " + path("missing.obj"));
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.output.find("missing.obj"), std::string::npos);
  EXPECT_EQ(std::count(missing.output.begin(), missing.output.end(), '\n'), 1) << missing.output;
  const Result noTemplate = run("hierarchy");
  EXPECT_EQ(noTemplate.status, 2);
  EXPECT_NE(noTemplate.output.find("--template"), std::string::npos);
  // The parser's own refusals, each one line, exit 2.
  const std::pair<const char*, const char*> refusals[] = {
      {"hierarchy --template", "n3dmm hierarchy: --template needs a value (FILE)"},
      {"eval --model x.n3dmm --json=1", "n3dmm eval: --json takes no value"},
      {"hierarchy stray", "n3dmm hierarchy: unexpected argument 'stray' (see n3dmm hierarchy --help)"},
      {"dataset", "n3dmm: give --data DIR, or all of --train, --test and --template"},
  };
  for (const auto& [arguments, message] : refusals) {
    const Result result = run(arguments);
    EXPECT_EQ(result.status, 2) << arguments;
    EXPECT_EQ(result.output, std::string(message) + "\n") << arguments;
  }
}

TEST_F(CliTest, SynthThenDatasetThenHierarchy) {
  const Result synth = run("synth --out " + path("faces") + " --subjects 1 --frames 10 --expressions mouth_open,eyebrow,mouth_side --seed 3");
  ASSERT_EQ(synth.status, 0) << synth.output;
  const n3dmm::Dataset dataset = n3dmm::loadDataset({path("faces"), {}, {}, {}, 10});
  // Three sequences of ten frames: frame 9 of each is a test mesh (interpolation protocol).
  EXPECT_EQ(dataset.train.count, 27u);
  EXPECT_EQ(dataset.test.count, 3u);
  EXPECT_GE(dataset.vertexCount(), 5000u);
  EXPECT_GE(dataset.attributeNames.size(), 8u);

  const Result summary = run("dataset --data " + path("faces"));
  ASSERT_EQ(summary.status, 0) << summary.output;
  EXPECT_NE(summary.output.find("27 meshes"), std::string::npos) << summary.output;
  EXPECT_NE(summary.output.find("3 connected components"), std::string::npos) << summary.output;

  const Result table = run("hierarchy --template " + path("faces/template.obj") + " --factors 4,4,4,4 --json");
  ASSERT_EQ(table.status, 0) << table.output;
  EXPECT_NE(table.output.find("\"level\": 4"), std::string::npos);
  EXPECT_NE(table.output.find("\"components\": 3"), std::string::npos);
  EXPECT_NE(table.output.find("\"total_ms\""), std::string::npos);

  // The same seed gives the same files.
  ASSERT_EQ(run("synth --out " + path("again") + " --subjects 1 --frames 10 --expressions mouth_open,eyebrow,mouth_side --seed 3").status, 0);
  auto bytes = [](const std::string& file) {
    std::ifstream stream(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(stream), {});
  };
  EXPECT_EQ(bytes(path("faces/train.npy")), bytes(path("again/train.npy")));
}

TEST_F(CliTest, EvalWithoutADatasetUsesTheModelFilesOwnTestMeshes) {
  const std::string model = std::string(N3DMM_SOURCE_DIR) + "/resources/default-face-model.n3dmm";
  const Result table = run("eval --model " + model);
  ASSERT_EQ(table.status, 0) << table.output;
  EXPECT_NE(table.output.find("16 test meshes of the model file's own test meshes"), std::string::npos) << table.output;
  const Result json = run("eval --model " + model + " --json");
  ASSERT_EQ(json.status, 0) << json.output;
  // The bundled meshes are a sample of the test split: the network beats PCA on them too.
  const double network = std::stod(json.output.substr(json.output.find("\"mean\": ") + 8));
  const double pca = std::stod(json.output.substr(json.output.rfind("\"mean\": ") + 8));
  EXPECT_GT(network, 0.05);
  EXPECT_LT(network, pca);
}

TEST_F(CliTest, BenchOfASubdividedTemplateTimesItsHierarchyAndOneMeshOnEveryThreadCount) {
  const Result bench = run("bench --subdivide 1 --threads 2 --batch 2");
  ASSERT_EQ(bench.status, 0) << bench.output;
  // The default template's 6,402 vertices, subdivided once: every edge gains its midpoint.
  EXPECT_NE(bench.output.find("default template subdivided (25508 vertices)"), std::string::npos) << bench.output;
  // The header names what runs the convolutions' products, so that figures from two machines compare.
  EXPECT_NE(bench.output.find("; products: oneDNN"), std::string::npos) << bench.output;
  for (const char* row : {"build the hierarchy                        1",
                          "decode one mesh                            1",
                          "decode one mesh                            2",
                          "decode a batch of 2    (per mesh)           2",
                          "training step, batch 2                      2"}) {
    EXPECT_NE(bench.output.find(row), std::string::npos) << row << "\n" << bench.output;
  }
  const Result withModel = run("bench --subdivide 1 --model " + path("any.n3dmm"));
  EXPECT_EQ(withModel.status, 2);
  EXPECT_NE(withModel.output.find("--subdivide refines the default template of a fresh network"),
            std::string::npos)
      << withModel.output;
}

TEST_F(CliTest, HierarchyReportsEveryLevelWithPerLevelHops) {
  const Result synth = run("synth --out " + path("faces") + " --subjects 1 --frames 10 --expressions mouth_open,eyebrow");
  ASSERT_EQ(synth.status, 0) << synth.output;
  const Result table = run("hierarchy --template " + path("faces/template.obj") + " --hops 2,2,1,1,1 --dilation 2,1,1,1,1");
  ASSERT_EQ(table.status, 0) << table.output;
  for (const char* level : {"\n    0 ", "\n    1 ", "\n    2 ", "\n    3 ", "\n    4 "}) {
    EXPECT_NE(table.output.find(level), std::string::npos) << table.output;
  }
  const Result wrongCount = run("hierarchy --template " + path("faces/template.obj") + " --hops 1,1");
  EXPECT_EQ(wrongCount.status, 1);
  EXPECT_NE(wrongCount.output.find("one per level"), std::string::npos) << wrongCount.output;
}

}  // namespace
