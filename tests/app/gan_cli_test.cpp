// End-to-end tests of the GAN commands: train-gan beside an autoencoder, resume, sample, sample-metrics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "model/geometry/mesh_io.h"
#include "model/format/checkpoint.h"
#include "tests/app/cli_runner.h"

namespace {

using n3dmm::testing::Result;
using n3dmm::testing::run;

using GanCliTest = n3dmm::testing::CliFolderTest;

TEST_F(GanCliTest, TrainsBesideAnAutoencoderResumesSamplesAndScores) {
  ASSERT_EQ(run("synth --out " + path("faces") + " --subjects 1 --frames 10 --expressions mouth_open,eyebrow,mouth_side --seed 2").status, 0);
  const std::string data = " --data " + path("faces") + " --threads 1";
  const Result autoencoder =
      run("train" + data + " --out " + path("ae.n3dmm") + " --epochs 1 --samples 2 --latent-gan-steps 200");
  ASSERT_EQ(autoencoder.status, 0) << autoencoder.output;
  EXPECT_NE(autoencoder.output.find("latent GAN: training 200 generator steps on the "), std::string::npos)
      << autoencoder.output;
  EXPECT_NE(autoencoder.output.find("latent GAN: 2 x 128 ReLU MLP on 16-d noise, 200 steps in "), std::string::npos)
      << autoencoder.output;

  const Result gan =
      run("train-gan" + data + " --beside " + path("ae.n3dmm") + " --out " + path("both.n3dmm") + " --keep best" +
          " --epochs 1 --batch 8 --critic-steps 2 --critic-warmup 1 --g-lr 5e-4 --latent 8 --save-every 0");
  ASSERT_EQ(gan.status, 0) << gan.output;
  EXPECT_NE(gan.output.find("epoch 1/1"), std::string::npos) << gan.output;
  const auto kept = [](const n3dmm::Checkpoint& checkpoint) {
    for (const auto& [key, value] : checkpoint.metadata)
      if (key == "gan_kept") return value;
    return std::string("(none)");
  };
  EXPECT_EQ(kept(n3dmm::loadCheckpoint(path("both.n3dmm"))).rfind("best epoch ", 0), 0u);
  EXPECT_NE(gan.output.find("start: validation MMD"), std::string::npos) << gan.output;
  EXPECT_NE(gan.output.find("  validation MMD"), std::string::npos) << gan.output;
  EXPECT_NE(gan.output.find("batch 8, 2 critic steps per generator step after 1 critic-only steps"),
            std::string::npos)
      << gan.output;
  // --resume continues the run with its own options, whatever the command line says.
  const Result resumed =
      run("train-gan" + data + " --out " + path("both.n3dmm") + " --epochs 2 --critic-steps 7 --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming at epoch 2 ("), std::string::npos) << resumed.output;
  EXPECT_NE(resumed.output.find("training 2 epochs"), std::string::npos) << resumed.output;
  EXPECT_NE(resumed.output.find("stopped after 2 epochs ("), std::string::npos) << resumed.output;
  EXPECT_NE(resumed.output.find(" critic steps): finished the 2 epochs asked for"), std::string::npos)
      << resumed.output;
  EXPECT_NE(resumed.output.find("batch 8, 2 critic steps per generator step after 1 critic-only steps"),
            std::string::npos)
      << resumed.output;
  EXPECT_EQ(resumed.output.find("start: validation"), std::string::npos) << resumed.output;
  const n3dmm::Checkpoint both = n3dmm::loadCheckpoint(path("both.n3dmm"));
  ASSERT_TRUE(both.autoencoder && both.generator && both.pca);
  EXPECT_EQ(both.generator->training.epoch, 2);
  EXPECT_EQ(both.generator->architecture.latentSize, 8);
  EXPECT_EQ(kept(both), "last epoch 2") << "the default";
  EXPECT_EQ(both.autoencoder->architecture.latentSize, 16);

  const Result sample =
      run("sample --model " + path("both.n3dmm") + " --count 3 --out " + path("gan") + " --seed 4");
  ASSERT_EQ(sample.status, 0) << sample.output;
  const n3dmm::Mesh templateMesh = n3dmm::readMesh(path("faces/template.obj"));
  for (const char* name : {"sample-000.obj", "sample-001.obj", "sample-002.obj"}) {
    const n3dmm::Mesh mesh = n3dmm::readMesh(path("gan/") + name);
    EXPECT_EQ(mesh.vertexCount(), templateMesh.vertexCount()) << name;
    EXPECT_EQ(mesh.triangles, templateMesh.triangles) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(path("gan/sample-003.obj")));
  ASSERT_EQ(run("sample --model " + path("both.n3dmm") + " --count 1 --out " + path("pca") + " --source pca")
                .status,
            0);
  ASSERT_EQ(run("sample --model " + path("ae.n3dmm") + " --count 1 --out " + path("ae") + " --truncation 0.5")
                .status,
            0);
  EXPECT_TRUE(std::filesystem::exists(path("ae/sample-000.obj")));
  // The latent GAN's codes decode to meshes of the template, the same for the same seed.
  for (const char* folder : {"latent-gan", "latent-gan-again"}) {
    const Result latent = run("sample --model " + path("ae.n3dmm") + " --count 2 --out " + path(folder) +
                              " --source latent-gan --seed 3");
    ASSERT_EQ(latent.status, 0) << latent.output;
    EXPECT_NE(latent.output.find("from the latent GAN on the autoencoder's codes"), std::string::npos)
        << latent.output;
  }
  const n3dmm::Mesh latentMesh = n3dmm::readMesh(path("latent-gan/sample-001.obj"));
  EXPECT_EQ(latentMesh.triangles, templateMesh.triangles);
  EXPECT_EQ(latentMesh.positions, n3dmm::readMesh(path("latent-gan-again/sample-001.obj")).positions);

  const Result metrics = run("sample-metrics --model " + path("both.n3dmm") + data + " --count 4 --json");
  ASSERT_EQ(metrics.status, 0) << metrics.output;
  for (const char* key : {"\"gan\"", "\"autoencoder\"", "\"pca\"", "\"train split\"", "\"mmd\"", "\"nna\""}) {
    EXPECT_NE(metrics.output.find(key), std::string::npos) << key << "\n" << metrics.output;
  }
  const Result table = run("sample-metrics --model " + path("ae.n3dmm") + data + " --count 3 --csv " +
                           path("metrics.csv") + " --markdown " + path("metrics.md"));
  ASSERT_EQ(table.status, 0) << table.output;
  EXPECT_EQ(table.output.find("\ngan "), std::string::npos) << table.output;
  EXPECT_NE(table.output.find("autoencoder"), std::string::npos) << table.output;
  // The same table as CSV and Markdown: one row per route the file has, and the real meshes' row.
  std::ifstream csv(path("metrics.csv"));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "method,samples,mmd,cov,nna");
  std::vector<std::string> methods;
  while (std::getline(csv, line)) methods.push_back(line.substr(0, line.find(',')));
  EXPECT_EQ(methods, (std::vector<std::string>{"latent-gan", "gmm", "autoencoder", "pca", "train split"}));
  std::stringstream markdown;
  markdown << std::ifstream(path("metrics.md")).rdbuf();
  EXPECT_NE(markdown.str().find("| route | samples | MMD (lower is better) |"), std::string::npos) << markdown.str();
  EXPECT_NE(markdown.str().find("| gmm | 3 | "), std::string::npos) << markdown.str();
}

// The CSV rows of a sample-metrics table: route -> its numbers after the name.
std::map<std::string, std::vector<double>> csvRows(const std::string& file) {
  std::map<std::string, std::vector<double>> rows;
  std::ifstream csv(file);
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::string name, field;
    std::getline(fields, name, ',');
    while (std::getline(fields, field, ',')) rows[name].push_back(std::stod(field));
  }
  return rows;
}

TEST_F(GanCliTest, SeveralDrawsReportTheMeanAndRangeOfTheDrawsSeedBySeed) {
  ASSERT_EQ(run("synth --out " + path("faces") + " --subjects 1 --frames 10 --expressions mouth_open,eyebrow --seed 3").status, 0);
  const std::string data = " --data " + path("faces") + " --threads 1";
  ASSERT_EQ(run("train" + data + " --out " + path("ae.n3dmm") + " --epochs 1 --samples 2 --latent-gan-steps 0").status, 0);
  const std::string metrics = "sample-metrics --model " + path("ae.n3dmm") + data + " --count 3";
  const Result several = run(metrics + " --seed 4 --draws 3 --csv " + path("three.csv"));
  ASSERT_EQ(several.status, 0) << several.output;
  EXPECT_NE(several.output.find("means of 3 draws"), std::string::npos) << several.output;
  std::ifstream header(path("three.csv"));
  std::string columns;
  std::getline(header, columns);
  EXPECT_EQ(columns, "method,samples,mmd,cov,nna,draws,mmd_low,mmd_high,cov_low,cov_high,nna_low,nna_high");
  const auto rows = csvRows(path("three.csv"));
  std::vector<std::map<std::string, std::vector<double>>> singles;
  for (int seed : {4, 5, 6}) {
    const std::string file = path("seed" + std::to_string(seed) + ".csv");
    ASSERT_EQ(run(metrics + " --seed " + std::to_string(seed) + " --csv " + file).status, 0);
    singles.push_back(csvRows(file));
  }
  ASSERT_EQ(rows.size(), singles.front().size());
  for (const auto& [route, values] : rows) {
    ASSERT_EQ(values.size(), 11u) << route;
    EXPECT_EQ(values[4], 3) << route;
    for (int metric = 0; metric < 3; ++metric) {  // mmd, cov, nna: the mean and range of the three single draws
      double sum = 0, low = 1e30, high = -1e30;
      for (const auto& single : singles) {
        const double value = single.at(route)[static_cast<size_t>(1 + metric)];
        sum += value;
        low = std::min(low, value);
        high = std::max(high, value);
      }
      EXPECT_NEAR(values[static_cast<size_t>(1 + metric)], sum / 3, 1e-5) << route << " metric " << metric;
      EXPECT_NEAR(values[static_cast<size_t>(5 + 2 * metric)], low, 1e-6) << route << " metric " << metric;
      EXPECT_NEAR(values[static_cast<size_t>(6 + 2 * metric)], high, 1e-6) << route << " metric " << metric;
    }
  }
  EXPECT_LT(rows.at("pca")[5], rows.at("pca")[6]);  // different draws, different distances
  EXPECT_LT(rows.at("train split")[5], rows.at("train split")[6]);
}

TEST_F(GanCliTest, BadRequestsFailWithOneClearLine) {
  const Result overview = run("--help");
  EXPECT_EQ(overview.status, 0);
  for (const char* command : {"train-gan", "sample", "sample-metrics"}) {
    EXPECT_NE(overview.output.find(command), std::string::npos) << command;
    const Result help = run(std::string(command) + " --help");
    EXPECT_EQ(help.status, 0) << command;
    EXPECT_NE(help.output.find("Usage: n3dmm " + std::string(command)), std::string::npos) << help.output;
  }
  const Result badSource = run("sample --model x.n3dmm --out " + path("s") + " --source gaussian");
  EXPECT_EQ(badSource.status, 2);
  EXPECT_NE(badSource.output.find("--source"), std::string::npos) << badSource.output;
  for (const char* option : {"--critic-input pixels", "--keep middle", "--pack 3"}) {
    const Result bad = run("train-gan --data " + path("nothing") + " --out " + path("g.n3dmm") + " " + option);
    EXPECT_EQ(bad.status, 2) << option << "\n" << bad.output;
    EXPECT_NE(bad.output.find(std::string(option).substr(0, std::string(option).find(' '))), std::string::npos)
        << bad.output;
  }
  const Result missing = run("sample --model " + path("missing.n3dmm") + " --out " + path("s"));
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.output.find("missing.n3dmm"), std::string::npos) << missing.output;
  const Result noResume =
      run("train-gan --data " + path("nothing") + " --out " + path("g.n3dmm") + " --resume");
  EXPECT_EQ(noResume.status, 1);
  EXPECT_NE(noResume.output.find("nothing to resume"), std::string::npos) << noResume.output;
}

}  // namespace
