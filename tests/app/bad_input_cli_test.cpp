// GCC 12 reports a false -Wstringop-overflow inside std::vector<float> copies here (GCC bug 106199).
#pragma GCC diagnostic ignored "-Wstringop-overflow"

// Bad input through the real n3dmm binary, for the classes of docs/bad-input.md that need a whole command:
// files the user may not read, a disk that fills during a save, a model file from a newer n3dmm, options
// and datasets that do not fit the model.
#include <grp.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "model/core/atomic_file.h"
#include "model/format/checkpoint.h"
#include "tests/app/cli_runner.h"
#include "tests/model/training/training_fixtures.h"

namespace {

namespace fs = std::filesystem;
using n3dmm::testing::Result;
using n3dmm::testing::run;

// The uid and gid of 'nobody' on Debian: a user that owns none of the test's files.
constexpr uid_t kNobody = 65534;

// Runs a shell command line; stdout and stderr together.
Result runShell(const std::string& commandLine) {
  Result result;
  FILE* pipe = ::popen((commandLine + " 2>&1").c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer{};
  size_t read = 0;
  while ((read = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), read);
  const int status = ::pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// Runs a shell command line, as an unprivileged user when the test runs as root (root reads files whatever
// their permissions, so a permission test must drop that privilege to mean anything).
Result runWithoutPrivileges(const std::string& commandLine) {
  if (::geteuid() != 0) return runShell(commandLine);
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const pid_t child = ::fork();
  if (child == 0) {  // only async-signal-safe calls until exec: the test process has threads
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    if (::setgroups(0, nullptr) != 0 || ::setgid(kNobody) != 0 || ::setuid(kNobody) != 0) ::_exit(125);
    ::execl("/bin/sh", "sh", "-c", commandLine.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  Result result;
  std::array<char, 4096> buffer{};
  ssize_t got = 0;
  while ((got = ::read(fds[0], buffer.data(), buffer.size())) != 0) {
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) break;
    result.output.append(buffer.data(), static_cast<size_t>(got));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

int lineCount(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

std::set<std::string> filesIn(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) names.insert(entry.path().filename().string());
  return names;
}

// A small sphere dataset and a model trained on it for one epoch, shared by the tests of this file.
class BadInputCliTest : public n3dmm::testing::CliFolderTest {
 protected:
  static void SetUpTestSuite() {
    shared_ = new fs::path(fs::temp_directory_path() / ("n3dmm-BadInputCliTest-shared-" + std::to_string(::getpid())));
    fs::remove_all(*shared_);
    fs::create_directories(*shared_);
    fs::permissions(*shared_, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                  fs::perms::others_read | fs::perms::others_exec);
    const n3dmm::Dataset dataset = n3dmm::testing::smallDataset(20, 4, 21);
    n3dmm::writeNeural3dmmDataset(*shared_ / "spheres", dataset.templateMesh, {}, dataset.train, dataset.test);
    const Result trained = run("train --data " + (*shared_ / "spheres").string() + " --threads 1 --latent 4 --samples 2 --latent-gan-steps 0" +
                               " --epochs 1 --out " + (*shared_ / "model.n3dmm").string());
    ASSERT_EQ(trained.status, 0) << trained.output;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*shared_);
    delete shared_;
    shared_ = nullptr;
  }
  void SetUp() override {
    CliFolderTest::SetUp();
    // Readable and searchable by the unprivileged user of runWithoutPrivileges.
    fs::permissions(directory_, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                    fs::perms::others_read | fs::perms::others_exec);
  }
  static std::string spheres() { return (*shared_ / "spheres").string(); }
  static std::string model() { return (*shared_ / "model.n3dmm").string(); }
  static fs::path* shared_;
};
fs::path* BadInputCliTest::shared_ = nullptr;

TEST_F(BadInputCliTest, UnreadableMeshNpyAndModelFilesAreRefusedNamingTheFileAndTheReason) {
  // Copies of good files, then unreadable to everyone but root; run by a user who is not root.
  fs::copy_file(spheres() + "/template.obj", path("template.obj"));
  fs::copy_file(spheres() + "/train.npy", path("train.npy"));
  fs::copy_file(spheres() + "/test.npy", path("test.npy"));
  fs::copy_file(model(), path("model.n3dmm"));
  for (const char* name : {"template.obj", "train.npy", "model.n3dmm"}) fs::permissions(path(name), fs::perms::none);
  fs::permissions(path("test.npy"), fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  const std::string cli = N3DMM_CLI;

  const Result mesh = runWithoutPrivileges(cli + " hierarchy --template " + path("template.obj"));
  EXPECT_EQ(mesh.status, 1) << mesh.output;
  EXPECT_EQ(mesh.output, "n3dmm hierarchy: " + path("template.obj") + ": cannot open for reading: Permission denied\n");

  fs::permissions(path("template.obj"), fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  const Result npy = runWithoutPrivileges(cli + " train --train " + path("train.npy") + " --test " + path("test.npy") +
                                          " --template " + path("template.obj") + " --out " + path("never.n3dmm"));
  EXPECT_EQ(npy.status, 1) << npy.output;
  EXPECT_EQ(lineCount(npy.output), 1) << npy.output;
  EXPECT_NE(npy.output.find(path("train.npy") + ": cannot open for reading: Permission denied"), std::string::npos)
      << npy.output;

  const Result checkpoint = runWithoutPrivileges(cli + " eval --model " + path("model.n3dmm"));
  EXPECT_EQ(checkpoint.status, 1) << checkpoint.output;
  EXPECT_EQ(checkpoint.output, "n3dmm eval: " + path("model.n3dmm") + ": cannot open for reading: Permission denied\n");
  EXPECT_FALSE(fs::exists(path("never.n3dmm")));
}

TEST_F(BadInputCliTest, FullDiskDuringASaveFailsClearlyKeepsTheOldModelAndLeavesNoTemporaryFile) {
  // A real full disk: a tmpfs that holds the old model and not a second copy, mounted in a private mount
  // namespace (unshare -m) so that it exists for that one command line only.
  const auto oldSize = fs::file_size(model());
  const std::string disk = path("disk");
  fs::create_directories(disk);
  std::ofstream(path("full-disk.sh"))
      << "mount -t tmpfs -o size=" << oldSize * 3 / 2 / 1024 + 8 << "k tmpfs " << disk << " || exit 99\n"
      << "cp " << model() << " " << disk << "/model.n3dmm || exit 98\n"
      << N3DMM_CLI << " train --data " << spheres() << " --threads 1 --latent 4 --samples 2 --latent-gan-steps 0 --epochs 1 --out "
      << disk << "/model.n3dmm\n"
      << "echo \"exit $?\"\n"
      << "cmp " << model() << " " << disk << "/model.n3dmm && echo 'old file intact'\n"
      << "ls -A " << disk << "\n";
  const Result full = runShell("unshare -m sh " + path("full-disk.sh"));
  if (full.status == 99 || full.output.find("unshare failed") != std::string::npos) {
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root and a private mount namespace): " << full.output
                 << "; Checkpoint.FailedWriteLeavesTheOldFileIntactAndNoTemporaryFiles covers the library with a "
                    "file size limit";
  }
  std::printf("%s", full.output.c_str());
  EXPECT_NE(full.output.find("n3dmm train: " + disk + "/model.n3dmm: "), std::string::npos) << full.output;
  EXPECT_NE(full.output.find("exit 1\n"), std::string::npos) << full.output;
  EXPECT_NE(full.output.find("old file intact\nmodel.n3dmm\n"), std::string::npos)
      << "the old file changed or a temporary file stayed:\n"
      << full.output;
}

TEST_F(BadInputCliTest, AModelFileOfANewerFormatVersionSaysWhichVersionAndWhichThisBuildReads) {
  std::string bytes = n3dmm::readFileBytes(model());
  const uint32_t newer = 7;  // the format version is the little-endian uint32 after the 8-byte magic
  std::memcpy(&bytes[8], &newer, sizeof newer);
  std::ofstream(path("newer.n3dmm"), std::ios::binary) << bytes;
  const Result eval = run("eval --model " + path("newer.n3dmm"));
  EXPECT_EQ(eval.status, 1);
  EXPECT_EQ(eval.output, "n3dmm eval: " + path("newer.n3dmm") +
                             ": written by a newer n3dmm (format version 7, this build reads up to 1)\n");
}

TEST_F(BadInputCliTest, OptionsThatDoNotFitAreRefusedInOneLineBeforeAnyWork) {
  // An unknown split in --sample.
  const Result split = run("export --model " + model() + " --sample valid:2 --out " + path("x.obj"));
  EXPECT_EQ(split.status, 2);
  EXPECT_EQ(split.output, "n3dmm export: --sample valid:2: expected the split test, train or bundled before ':'\n");

  // train option values.
  const std::string data = " --data " + spheres() + " --threads 1 --latent 4 --samples 2";
  const Result preset = run("train" + data + " --arch enormous --out " + path("p.n3dmm"));
  EXPECT_EQ(preset.status, 1) << preset.output;
  EXPECT_EQ(lineCount(preset.output), 1) << preset.output;
  EXPECT_NE(preset.output.find("unknown architecture preset 'enormous' (expected simple, large, dilated or coma)"),
            std::string::npos)
      << preset.output;
  const Result filters = run("train" + data + " --encoder-filters 16,x --out " + path("f.n3dmm"));
  EXPECT_EQ(filters.status, 2) << filters.output;
  EXPECT_NE(filters.output.find("n3dmm train: --encoder-filters: expected comma-separated integers in [1, 4096], "
                                "got '16,x'"),
            std::string::npos)
      << filters.output;
  const Result epochs = run("train" + data + " --epochs many --out " + path("e.n3dmm"));
  EXPECT_EQ(epochs.status, 2) << epochs.output;
  EXPECT_NE(epochs.output.find("n3dmm train: --epochs: expected an integer in [1, 1000000], got 'many'"),
            std::string::npos)
      << epochs.output;

  // --out in a folder that does not exist: refused before the data is read or a step is trained.
  for (const std::string& command : std::vector<std::string>{"train", "train-gan"}) {
    const Result nowhere = run(command + data + " --out " + path("no/such/folder/m.n3dmm"));
    EXPECT_EQ(nowhere.status, 1) << nowhere.output;
    EXPECT_EQ(nowhere.output, "n3dmm " + command + ": --out: '" + path("no/such/folder/m.n3dmm") +
                                  "': the folder '" + path("no/such/folder") + "' does not exist\n");
  }
  EXPECT_EQ(filesIn(directory_), std::set<std::string>{});
}

TEST_F(BadInputCliTest, ADatasetOfAnotherTopologyIsRefusedByExportAndTrainGanBeside) {
  // A dataset whose template is a single triangle: not the model's topology.
  n3dmm::Mesh triangle;
  triangle.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  triangle.triangles = {{0, 1, 2}};
  n3dmm::MeshSet set;
  for (int copy = 0; copy < 4; ++copy) {
    set.positions.insert(set.positions.end(), triangle.positions.begin(), triangle.positions.end());
    set.labels.push_back(std::to_string(copy));
  }
  set.count = 4;
  n3dmm::writeNeural3dmmDataset(path("triangle"), triangle, {}, set, set);
  const size_t vertices = n3dmm::loadCheckpoint(model()).templateMesh.vertexCount();

  const Result exported = run("export --model " + model() + " --sample test:0 --data " + path("triangle") +
                              " --out " + path("x.obj"));
  EXPECT_EQ(exported.status, 1) << exported.output;
  EXPECT_EQ(lineCount(exported.output), 1) << exported.output;
  EXPECT_NE(exported.output.find(": not the model's topology (expected " + std::to_string(vertices) +
                                 " vertices and the template's faces, found 3 vertices)"),
            std::string::npos)
      << exported.output;

  const std::string gan = " --threads 1 --epochs 1 --batch 4 --critic-steps 1 --latent 4 --save-every 0 --samples 1";
  const Result beside = run("train-gan --data " + path("triangle") + gan + " --beside " + model() + " --out " +
                            path("g.n3dmm"));
  EXPECT_EQ(beside.status, 1) << beside.output;
  EXPECT_EQ(lineCount(beside.output), 1) << beside.output;
  EXPECT_NE(beside.output.find(model() + ": its template differs from "), std::string::npos) << beside.output;
  EXPECT_NE(beside.output.find("(not the same topology)"), std::string::npos) << beside.output;

  // A file with a generator and no autoencoder cannot carry a second generator beside an autoencoder.
  const Result alone = run("train-gan --data " + spheres() + gan + " --out " + path("gan-only.n3dmm"));
  ASSERT_EQ(alone.status, 0) << alone.output;
  ASSERT_FALSE(static_cast<bool>(n3dmm::loadCheckpoint(path("gan-only.n3dmm")).autoencoder));
  const Result noAutoencoder = run("train-gan --data " + spheres() + gan + " --beside " + path("gan-only.n3dmm") +
                                   " --out " + path("g2.n3dmm"));
  EXPECT_EQ(noAutoencoder.status, 1) << noAutoencoder.output;
  EXPECT_EQ(noAutoencoder.output, "n3dmm train-gan: " + path("gan-only.n3dmm") +
                                      ": holds no autoencoder to store the generator beside\n");
  EXPECT_FALSE(fs::exists(path("g.n3dmm")));
  EXPECT_FALSE(fs::exists(path("g2.n3dmm")));
  EXPECT_FALSE(fs::exists(path("x.obj")));
}

}  // namespace
