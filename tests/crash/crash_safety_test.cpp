// Crash safety: a process that keeps saving a checkpoint and a mesh export (n3dmm_crash_writer) is killed
// with SIGKILL, 50 times, at moments chosen from its own progress: it announces every stage of every atomic
// write (temporary created, temporary complete, target replaced) and waits there for the test, which lets it
// go on or kills it. After every kill each file is, byte for byte, the complete old or new version the
// stages say it must be, and the next write removes the temporary files the killed writers left behind.
// Nothing depends on timing: the kills land at every stage, in a seeded order.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "model/format/checkpoint.h"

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

// The writer in its stepped mode: each stage line it prints is answered with one byte to go on, or a kill.
class SteppedWriter {
 public:
  explicit SteppedWriter(const std::vector<std::string>& arguments) {
    int fromWriter[2], toWriter[2];
    if (::pipe(fromWriter) != 0 || ::pipe(toWriter) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fromWriter[1], STDOUT_FILENO);
      ::dup2(toWriter[0], STDIN_FILENO);
      for (int fd : {fromWriter[0], fromWriter[1], toWriter[0], toWriter[1]}) ::close(fd);
      std::vector<char*> argv;
      std::string program = N3DMM_CRASH_WRITER;
      argv.push_back(program.data());
      std::vector<std::string> copies = arguments;
      for (std::string& argument : copies) argv.push_back(argument.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(fromWriter[1]);
    ::close(toWriter[0]);
    output_ = fromWriter[0];
    input_ = toWriter[1];
  }
  ~SteppedWriter() {
    if (pid_ > 0 && !reaped_) kill();
    if (output_ >= 0) ::close(output_);
    if (input_ >= 0) ::close(input_);
  }

  // The writer's next line without its newline; empty when it ended or said nothing for a minute (a hang).
  std::string nextLine() {
    std::string line;
    for (char c = 0;;) {
      pollfd readable{output_, POLLIN, 0};
      if (::poll(&readable, 1, 60000) != 1 || ::read(output_, &c, 1) != 1) return "";
      if (c == '\n') return line;
      line += c;
    }
  }
  void proceed() { ASSERT_EQ(::write(input_, "g", 1), 1); }
  // SIGKILL; true when the writer died of it (and not before).
  bool kill() {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    reaped_ = true;
    return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  }

 private:
  pid_t pid_ = -1;
  int output_ = -1, input_ = -1;
  bool reaped_ = false;
};

std::set<std::string> temporaryFiles(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) names.insert(name);
  }
  return names;
}

// What the writer announces at event e of its loop, and which version each file then holds.
struct WriterEvent {
  std::string line;       // "created model.n3dmm", ...
  bool checkpoint = true;  // the file written: the checkpoint, else the export
  int version = 0;         // 0: a, 1: b
  int stage = 0;           // 0 created, 1 complete, 2 replaced
};

WriterEvent writerEvent(int index, const std::string& checkpointName, const std::string& exportName) {
  static const char* const kStages[3] = {"created", "complete", "replaced"};
  WriterEvent event;
  event.version = (index / 6) % 2;  // a, b, a, ...: each version writes the checkpoint then the export
  event.checkpoint = index % 6 < 3;
  event.stage = index % 3;
  event.line = std::string(kStages[event.stage]) + " " + (event.checkpoint ? checkpointName : exportName);
  return event;
}

TEST(CrashSafetyTest, FilesOfAKilledWriterAreTheCompleteOldOrNewVersion) {
  const fs::path folder = fs::temp_directory_path() / ("n3dmm-crash-" + std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder / "reference");
  const std::string model = std::string(N3DMM_SOURCE_DIR) + "/resources/default-face-model.n3dmm";
  const fs::path checkpoint = folder / "model.n3dmm";

  ::signal(SIGPIPE, SIG_IGN);  // a writer that dies early fails the test, not the process
  constexpr int kKills = 50;
  constexpr int kEventsPerCycle = 12;  // a then b, two files each, three stages each
  std::mt19937 random(20261215);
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
    int checkpointHolds = 0, exportHolds = 0;  // the versions the files must hold

    // Every event of two cycles at least once, in a seeded order.
    std::vector<int> killAt;
    for (int kill = 0; kill < kKills / 2; ++kill) killAt.push_back(kill % (2 * kEventsPerCycle));
    std::shuffle(killAt.begin(), killAt.end(), random);
    int exportA = 0, exportB = 0;
    for (int kill = 0; kill < kKills / 2; ++kill) {
      SteppedWriter writer({model, checkpoint.string(), exported.string()});
      ASSERT_EQ(writer.nextLine(), "ready") << "the writer did not start";
      WriterEvent event;
      for (int index = 0; index <= killAt[kill]; ++index) {
        event = writerEvent(index, checkpoint.filename().string(), exported.filename().string());
        ASSERT_EQ(writer.nextLine(), event.line) << "kill " << kill << ", event " << index;
        if (event.stage == 2) (event.checkpoint ? checkpointHolds : exportHolds) = event.version;
        if (index < killAt[kill]) writer.proceed();
      }
      ASSERT_TRUE(writer.kill()) << "the writer ended before the kill";
      const std::set<std::string> left = temporaryFiles(folder);
      interrupted.insert(left.begin(), left.end());
      if (event.stage < 2) {
        const std::string prefix = "." + (event.checkpoint ? checkpoint : exported).filename().string() + ".tmp.";
        const bool leftTemporary = std::any_of(left.begin(), left.end(), [&](const std::string& name) {
          return name.rfind(prefix, 0) == 0;
        });
        EXPECT_TRUE(leftTemporary) << "kill " << kill << " at '" << event.line << "' left no " << prefix << "*";
      }
      const std::string savedCheckpoint = bytes(checkpoint), savedExport = bytes(exported);
      const bool isA = savedCheckpoint == checkpointVersions[0], isB = savedCheckpoint == checkpointVersions[1];
      ASSERT_TRUE(isA || isB) << "kill " << kill << ": the checkpoint is neither version (" << savedCheckpoint.size()
                              << " bytes)";
      EXPECT_EQ(isB ? 1 : 0, checkpointHolds) << "kill " << kill << " at '" << event.line << "'";
      checkpointA += isA;
      checkpointB += isB;
      const bool exportIsA = savedExport == exportVersions[0], exportIsB = savedExport == exportVersions[1];
      ASSERT_TRUE(exportIsA || exportIsB) << "kill " << kill << ": the " << extension << " is neither version ("
                                          << savedExport.size() << " bytes)";
      EXPECT_EQ(exportIsB ? 1 : 0, exportHolds) << "kill " << kill << " at '" << event.line << "'";
      exportA += exportIsA;
      exportB += exportIsB;
    }
    // The kills landed at every stage of both versions' writes.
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
