#pragma once
// Running the built n3dmm binary from end-to-end tests, each test in its own scratch folder.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace n3dmm::testing {

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr together
};

inline Result run(const std::string& arguments) {
  Result result;
  const std::string command = std::string(N3DMM_CLI) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer{};
  size_t read = 0;
  while ((read = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), read);
  const int status = pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// The n3dmm binary as a child whose output the test reads line by line, so that it acts on what the
// program reports (here: kills it right after it says a save is complete), never on elapsed time.
class RunningCli {
 public:
  // environment: "NAME=value ..." set for the program only (env(1)), e.g. a distributed rank's.
  explicit RunningCli(const std::string& arguments, const std::string& environment = "",
                      const std::string& launcher = "") {
    const std::string command = "exec " + (environment.empty() ? "" : "env " + environment + " ") +
                                (launcher.empty() ? "" : launcher + " ") + std::string(N3DMM_CLI) + " " + arguments +
                                " 2>&1";
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
    pid_ = ::fork();
    if (pid_ == 0) {  // only async-signal-safe calls until exec: the test process has threads
      ::dup2(fds[1], STDOUT_FILENO);
      ::close(fds[0]);
      ::close(fds[1]);
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    output_ = ::fdopen(fds[0], "r");
  }
  ~RunningCli() {
    if (pid_ > 0 && !waited_) {
      ::kill(pid_, SIGKILL);
      wait();
    }
    if (output_) std::fclose(output_);
  }
  RunningCli(const RunningCli&) = delete;
  RunningCli& operator=(const RunningCli&) = delete;

  // The next line of output without its newline; nullopt once the program has ended and all is read.
  std::optional<std::string> nextLine() {
    std::string line;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, output_)) {
      line += buffer;
      if (!line.empty() && line.back() == '\n') {
        line.pop_back();
        return line;
      }
    }
    if (line.empty()) return std::nullopt;
    return line;
  }
  void kill(int signal) { ::kill(pid_, signal); }
  // Everything the program writes until it ends, then its exit status (-1 when a signal ended it).
  Result finish() {
    Result result;
    while (const std::optional<std::string> line = nextLine()) result.output += *line + "\n";
    const int status = wait();
    result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return result;
  }
  int wait() {  // the raw waitpid status
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    waited_ = true;
    return status;
  }

 private:
  pid_t pid_ = -1;
  bool waited_ = false;
  std::FILE* output_ = nullptr;
};

// A fresh folder per test, named after the suite and the test, removed afterwards.
class CliFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    directory_ = std::filesystem::temp_directory_path() / ("n3dmm-" + std::string(info->test_suite_name()) + "-" +
                                                           std::to_string(::getpid()) + "-" + info->name());
    std::filesystem::remove_all(directory_);
    std::filesystem::create_directories(directory_);
  }
  void TearDown() override { std::filesystem::remove_all(directory_); }
  std::string path(const std::string& name) const { return (directory_ / name).string(); }
  std::filesystem::path directory_;
};

}  // namespace n3dmm::testing
