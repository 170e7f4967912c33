// End-to-end tests of the research commands: Chebyshev and ordering-ablation training, `n3dmm compare`.
#include <gtest/gtest.h>
#include <signal.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "model/format/checkpoint.h"
#include "model/io/comparison.h"
#include "tests/app/cli_runner.h"

namespace {

using n3dmm::testing::Result;
using n3dmm::testing::run;
using n3dmm::testing::RunningCli;
using ResearchCliTest = n3dmm::testing::CliFolderTest;

std::string fileText(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

TEST_F(ResearchCliTest, ComaPresetAndRandomOrderingsTrainAndEvaluate) {
  ASSERT_EQ(run("synth --out " + path("faces") + " --subjects 1 --frames 10 --expressions mouth_open,eyebrow,mouth_side --seed 4").status, 0);
  const std::string data = " --data " + path("faces") + " --threads 1 --epochs 1 --latent 4 --samples 2";
  const Result coma = run("train" + data + " --latent-gan-steps 0 --arch coma --out " + path("coma.n3dmm"));
  ASSERT_EQ(coma.status, 0) << coma.output;
  EXPECT_NE(coma.output.find("coma preset, cheb convolutions"), std::string::npos) << coma.output;
  const n3dmm::Checkpoint checkpoint = n3dmm::loadCheckpoint(path("coma.n3dmm"));
  EXPECT_EQ(checkpoint.autoencoder->architecture.convolution, "cheb");
  EXPECT_EQ(checkpoint.autoencoder->architecture.chebOrder, 6);
  const Result eval = run("eval --model " + path("coma.n3dmm") + " --data " + path("faces"));
  EXPECT_EQ(eval.status, 0) << eval.output;

  const Result ablation = run("train" + data + " --latent-gan-steps 0 --spiral-order random-per-mesh-and-epoch --out " + path("r.n3dmm"));
  ASSERT_EQ(ablation.status, 0) << ablation.output;
  EXPECT_NE(ablation.output.find("random-per-mesh-and-epoch spiral order"), std::string::npos) << ablation.output;
  bool recorded = false;
  for (const auto& [key, value] : n3dmm::loadCheckpoint(path("r.n3dmm")).metadata) {
    recorded = recorded || (key == "spiral_order" && value == "random-per-mesh-and-epoch");
  }
  EXPECT_TRUE(recorded);

  const Result unknown = run("train" + data + " --latent-gan-steps 0 --spiral-order random --out " + path("x.n3dmm"));
  EXPECT_NE(unknown.status, 0);
  EXPECT_NE(unknown.output.find("unknown spiral order 'random'"), std::string::npos) << unknown.output;
  const Result mixed = run("train" + data + " --latent-gan-steps 0 --operator cheb --spiral-order random-per-mesh --out " + path("x.n3dmm"));
  EXPECT_NE(mixed.status, 0);
  EXPECT_NE(mixed.output.find("needs spiral convolutions"), std::string::npos) << mixed.output;
  EXPECT_FALSE(std::filesystem::exists(path("x.n3dmm")));
}

TEST_F(ResearchCliTest, CompareWritesTheTableThePlotAndTheModelsAndContinuesWhereItStopped) {
  ASSERT_EQ(run("synth --out " + path("faces") + " --subjects 1 --frames 10 --expressions mouth_open,eyebrow,mouth_side --seed 4").status, 0);
  const std::string command = "compare --data " + path("faces") +
                              " --latent 2,4 --operators spiral,cheb --spiral-orders random-per-epoch --epochs 1 "
                              "--threads 1 --out " + path("report");
  const Result first = run(command);
  ASSERT_EQ(first.status, 0) << first.output;
  const std::filesystem::path report = path("report");
  const std::vector<n3dmm::ComparisonRow> rows =
      n3dmm::parseComparisonCsv(fileText(report / "results.csv"), "results.csv");
  ASSERT_EQ(rows.size(), 8u);  // 3 networks and PCA at 2 latent sizes
  for (const std::string method : {"spiral", "cheb", "spiral random-per-epoch", "PCA"}) {
    for (int latent : {2, 4}) {
      int found = 0;
      for (const auto& row : rows) {
        if (row.method != method || row.latentSize != latent) continue;
        ++found;
        EXPECT_GT(row.meanError, 0) << method;
        EXPECT_GT(row.parameters, 0) << method;
        EXPECT_EQ(row.epochs, method == "PCA" ? 0 : 1) << method;
      }
      EXPECT_EQ(found, 1) << method << " d=" << latent;
      if (method != "PCA") {
        std::string stem = method;
        for (char& c : stem) c = c == ' ' ? '-' : c;
        const auto model = report / "models" / (stem + "-d" + std::to_string(latent) + ".n3dmm");
        ASSERT_TRUE(std::filesystem::exists(model)) << model;
        EXPECT_EQ(n3dmm::loadCheckpoint(model).autoencoder->architecture.latentSize, latent);
      }
    }
  }
  const std::string table = fileText(report / "results.md");
  EXPECT_NE(table.find("| method | d = 2 | d = 4 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| spiral random-per-epoch |"), std::string::npos) << table;
  const std::string png = fileText(report / "error_vs_latent.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");

  // Run again: every row is reused, nothing retrained, the same table.
  const Result second = run(command);
  ASSERT_EQ(second.status, 0) << second.output;
  EXPECT_EQ(second.output.find("parameters\n"), std::string::npos) << second.output;
  EXPECT_NE(second.output.find("reused"), std::string::npos);
  EXPECT_EQ(fileText(report / "results.md"), table);

  const Result bad = run("compare --data " + path("faces") + " --operators spectral --out " + path("bad"));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("unknown operator 'spectral'"), std::string::npos) << bad.output;
}

TEST_F(ResearchCliTest, CompareOverSeveralSeedsReportsEachCellsMeanAndKeepsTheRowsOfOtherSeeds) {
  ASSERT_EQ(run("synth --out " + path("faces") + " --subjects 1 --frames 10 --expressions mouth_open,eyebrow,mouth_side --seed 4").status, 0);
  const std::string options =
      "compare --data " + path("faces") + " --latent 2 --operators spiral --epochs 1 --threads 1 --out " + path("report");
  const Result both = run(options + " --seed 1,3");
  ASSERT_EQ(both.status, 0) << both.output;
  const std::filesystem::path report = path("report");
  const auto rows = n3dmm::parseComparisonCsv(fileText(report / "results.csv"), "results.csv");
  ASSERT_EQ(rows.size(), 4u);  // spiral and PCA, two seeds
  double spiralSum = 0;
  std::vector<double> spiralErrors;
  for (const auto& row : rows) {
    EXPECT_TRUE(row.seed == 1 || row.seed == 3) << row.seed;
    if (row.method == "spiral") spiralErrors.push_back(row.meanError);
    if (row.method == "spiral") spiralSum += row.meanError;
  }
  ASSERT_EQ(spiralErrors.size(), 2u);
  EXPECT_NE(spiralErrors[0], spiralErrors[1]) << "the seeds trained the same network";
  EXPECT_TRUE(std::filesystem::exists(report / "models/spiral-d2.n3dmm"));
  EXPECT_TRUE(std::filesystem::exists(report / "models/spiral-d2-seed3.n3dmm"));
  EXPECT_EQ(n3dmm::loadCheckpoint(report / "models/spiral-d2-seed3.n3dmm").autoencoder->training.seed, 3u);
  char mean[32];
  std::snprintf(mean, sizeof(mean), "%.4f", spiralSum / 2);
  const std::string table = fileText(report / "results.md");
  EXPECT_NE(table.find("| spiral | " + std::string(mean) + " "), std::string::npos) << mean << "\n" << table;
  EXPECT_NE(table.find("; 2 seeds]"), std::string::npos) << table;
  EXPECT_NE(table.find("seeds 1, 3"), std::string::npos) << table;

  // One seed alone: its rows are reused and reported, the other seed's stay in the file.
  const Result one = run(options + " --seed 3");
  ASSERT_EQ(one.status, 0) << one.output;
  EXPECT_EQ(one.output.find("parameters\n"), std::string::npos) << one.output;
  EXPECT_EQ(n3dmm::parseComparisonCsv(fileText(report / "results.csv"), "results.csv").size(), 4u);
  const std::string single = fileText(report / "results.md");
  EXPECT_EQ(single.find("seeds]"), std::string::npos) << single;
  EXPECT_NE(single.find(", seed 3;"), std::string::npos) << single;

  const Result twice = run(options + " --seed 2,2");
  EXPECT_NE(twice.status, 0);
  EXPECT_NE(twice.output.find("--seed: 2 is listed twice"), std::string::npos) << twice.output;
}

TEST_F(ResearchCliTest, CompareKilledMidRowResumesThatRowFromItsLastSaveToTheWeightsOfARunNeverKilled) {
  ASSERT_EQ(run("synth --out " + path("faces") + " --subjects 1 --frames 10 --expressions mouth_open,eyebrow,mouth_side --seed 4").status, 0);
  const std::string options = "compare --data " + path("faces") +
                              " --latent 2 --operators spiral --epochs 4 --save-every 1 --threads 1 --out ";
  const std::string model = path("report") + "/models/spiral-d2.n3dmm";
  // Killed right after it reports its second save of the row (the report is the only synchronisation).
  std::string transcript;
  {
    RunningCli comparison(options + path("report"));
    while (const std::optional<std::string> line = comparison.nextLine()) {
      transcript += *line + "\n";
      if (line->rfind("saved " + model + " at epoch 2", 0) == 0) comparison.kill(SIGKILL);
    }
    const int status = comparison.wait();
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << transcript;
  }
  const int64_t savedEpoch = n3dmm::loadCheckpoint(model).autoencoder->training.epoch;
  ASSERT_TRUE(savedEpoch == 2 || savedEpoch == 3) << savedEpoch << "\n" << transcript;
  EXPECT_FALSE(std::filesystem::exists(path("report") + "/results.csv")) << "no row finished";

  // The saved run belongs to these settings only: under another seed the row is trained afresh.
  std::filesystem::create_directories(path("other") + "/models");
  std::filesystem::copy_file(model, path("other") + "/models/spiral-d2-seed2.n3dmm");
  const Result other = run(options + path("other") + " --seed 2");
  ASSERT_EQ(other.status, 0) << other.output;
  EXPECT_NE(other.output.find("saved with other settings; training afresh"), std::string::npos) << other.output;
  EXPECT_EQ(other.output.find("resuming"), std::string::npos) << other.output;

  const Result resumed = run(options + path("report"));
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming " + model + " at epoch " + std::to_string(savedEpoch + 1)), std::string::npos)
      << resumed.output;
  const Result straight = run(options + path("straight"));
  ASSERT_EQ(straight.status, 0) << straight.output;
  const n3dmm::Checkpoint a = n3dmm::loadCheckpoint(model);
  const n3dmm::Checkpoint b = n3dmm::loadCheckpoint(path("straight") + "/models/spiral-d2.n3dmm");
  EXPECT_EQ(a.autoencoder->training.epoch, 4);
  EXPECT_EQ(a.autoencoder->training.trainLossPerEpoch, b.autoencoder->training.trainLossPerEpoch);
  ASSERT_EQ(a.autoencoder->weights.size(), b.autoencoder->weights.size());
  for (size_t i = 0; i < a.autoencoder->weights.size(); ++i) {
    EXPECT_TRUE(torch::equal(a.autoencoder->weights[i].second, b.autoencoder->weights[i].second))
        << a.autoencoder->weights[i].first;
  }
  const auto rowOf = [&](const std::string& folder) {
    const auto rows = n3dmm::parseComparisonCsv(fileText(path(folder) + "/results.csv"), "results.csv");
    for (const auto& row : rows) {
      if (row.method == "spiral") return row;
    }
    ADD_FAILURE() << folder << ": no spiral row";
    return n3dmm::ComparisonRow{};
  };
  EXPECT_EQ(rowOf("report").epochs, 4);
  EXPECT_DOUBLE_EQ(rowOf("report").meanError, rowOf("straight").meanError);
}

}  // namespace
