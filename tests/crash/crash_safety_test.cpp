// Crash safety: a process that keeps saving a checkpoint and a mesh export (n3dmm_crash_writer) is killed
// with SIGKILL at random moments, 50 times. After every kill each file is, byte for byte, either the
// complete old or the complete new version, and the next write removes the temporary files the killed
// writers left behind.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "model/training/checkpoint.h"

namespace {

namespace fs = std::filesystem;

std::string bytes(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << stream.rdbuf();
  return buffer.str();
}

// Runs the writer to completion (its --once mode).
void runOnce(const std::vector<std::string>& arguments) {
  std::string command = N3DMM_CRASH_WRITER;
  for (const std::string& argument : arguments) command += " '" + argument + "'";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

// Starts the writer's endless loop; returns its pid once it has printed "ready" (set up, about to write).
pid_t startWriter(const std::vector<std::string>& arguments) {
  int pipeEnds[2];
  if (::pipe(pipeEnds) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipeEnds[1], STDOUT_FILENO);
    ::close(pipeEnds[0]);
    ::close(pipeEnds[1]);
    std::vector<char*> argv;
    std::string program = N3DMM_CRASH_WRITER;
    argv.push_back(program.data());
    std::vector<std::string> copies = arguments;
    for (std::string& argument : copies) argv.push_back(argument.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(pipeEnds[1]);
  pollfd ready{pipeEnds[0], POLLIN, 0};
  char text[16] = {};
  const bool started = ::poll(&ready, 1, 60000) == 1 && ::read(pipeEnds[0], text, sizeof text - 1) > 0 &&
                       std::string(text).rfind("ready", 0) == 0;
  ::close(pipeEnds[0]);
  if (!started) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    return -1;
  }
  return pid;
}

std::set<std::string> temporaryFiles(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) names.insert(name);
  }
  return names;
}

TEST(CrashSafetyTest, FilesOfAKilledWriterAreTheCompleteOldOrNewVersion) {
  const fs::path folder = fs::temp_directory_path() / ("n3dmm-crash-" + std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder / "reference");
  const std::string model = std::string(N3DMM_SOURCE_DIR) + "/resources/default-face-model.n3dmm";
  const fs::path checkpoint = folder / "model.n3dmm";

  std::mt19937 random(20261215);
  std::uniform_int_distribution<int> delayMs(0, 150);  // a save of both files takes about 60 ms
  constexpr int kKills = 50;
  int checkpointA = 0, checkpointB = 0;
  std::set<std::string> interrupted;  // temporaries found after a kill: each is an interrupted write
  for (const std::string extension : {".glb", ".ply"}) {
    const fs::path exported = folder / ("mesh" + extension);
    const fs::path referenceA = folder / "reference" / ("a" + extension), referenceB = folder / "reference" / ("b" + extension);
    runOnce({model, (folder / "reference" / "a.n3dmm").string(), referenceA.string(), "--once", "a"});
    runOnce({model, (folder / "reference" / "b.n3dmm").string(), referenceB.string(), "--once", "b"});
    const std::string checkpointVersions[2] = {bytes(folder / "reference" / "a.n3dmm"), bytes(folder / "reference" / "b.n3dmm")};
    const std::string exportVersions[2] = {bytes(referenceA), bytes(referenceB)};
    ASSERT_NE(checkpointVersions[0], checkpointVersions[1]);
    ASSERT_NE(exportVersions[0], exportVersions[1]);
    runOnce({model, checkpoint.string(), exported.string(), "--once", "a"});  // the old files

    int exportA = 0, exportB = 0;
    for (int kill = 0; kill < kKills / 2; ++kill) {
      const pid_t pid = startWriter({model, checkpoint.string(), exported.string()});
      ASSERT_GT(pid, 0) << "the writer did not start";
      std::this_thread::sleep_for(std::chrono::milliseconds(delayMs(random)));
      ::kill(pid, SIGKILL);
      int status = 0;
      ::waitpid(pid, &status, 0);
      ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the writer ended before the kill";
      const std::set<std::string> left = temporaryFiles(folder);
      interrupted.insert(left.begin(), left.end());
      const std::string savedCheckpoint = bytes(checkpoint), savedExport = bytes(exported);
      const bool isA = savedCheckpoint == checkpointVersions[0], isB = savedCheckpoint == checkpointVersions[1];
      ASSERT_TRUE(isA || isB) << "kill " << kill << ": the checkpoint is neither version (" << savedCheckpoint.size()
                              << " bytes)";
      checkpointA += isA;
      checkpointB += isB;
      const bool exportIsA = savedExport == exportVersions[0], exportIsB = savedExport == exportVersions[1];
      ASSERT_TRUE(exportIsA || exportIsB) << "kill " << kill << ": the " << extension << " is neither version ("
                                          << savedExport.size() << " bytes)";
      exportA += exportIsA;
      exportB += exportIsB;
    }
    // The kills landed at different moments of the loop: both versions were seen.
    EXPECT_GT(exportA, 0) << extension;
    EXPECT_GT(exportB, 0) << extension;
  }
  EXPECT_GT(checkpointA, 0);
  EXPECT_GT(checkpointB, 0);

  // A kill during a write leaves its temporary, which the next writer removes before its own first write.
  std::printf("%d kills: checkpoint seen as version a %d times, b %d times; %zu writes interrupted\n", kKills,
              checkpointA, checkpointB, interrupted.size());
  EXPECT_GT(interrupted.size(), 0u) << "no kill landed during a write";
  EXPECT_LE(temporaryFiles(folder).size(), 2u);
  runOnce({model, checkpoint.string(), (folder / "mesh.glb").string(), "--once", "b"});
  runOnce({model, checkpoint.string(), (folder / "mesh.ply").string(), "--once", "b"});
  EXPECT_TRUE(temporaryFiles(folder).empty());
  EXPECT_NO_THROW(n3dmm::loadCheckpoint(checkpoint));
  fs::remove_all(folder);
}

}  // namespace
