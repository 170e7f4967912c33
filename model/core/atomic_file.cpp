#include "model/core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace n3dmm {
namespace {

std::atomic<AtomicWriteObserver> writeObserver{nullptr};

void report(const std::filesystem::path& path, AtomicWriteStage stage) {
  if (const AtomicWriteObserver observer = writeObserver.load()) observer(path, stage);
}

std::string temporaryPrefixFor(const std::filesystem::path& path) { return "." + path.filename().string() + ".tmp."; }

std::filesystem::path temporaryPathFor(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  std::string name = temporaryPrefixFor(path) + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
  return path.parent_path() / name;
}

// A writer killed mid-write (SIGKILL, power loss) leaves its temporary file behind; the next write of the
// same file removes those of processes that no longer exist. Best effort: errors leave them in place.
void removeStaleTemporaries(const std::filesystem::path& path) {
  const std::string prefix = temporaryPrefixFor(path);
  const std::filesystem::path folder = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  std::error_code error;
  for (std::filesystem::directory_iterator entry(folder, error), end; !error && entry != end; entry.increment(error)) {
    const std::string name = entry->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const size_t dot = rest.find('.');
    if (dot == 0 || dot == std::string::npos) continue;
    char* pidEnd = nullptr;
    const long pid = std::strtol(rest.c_str(), &pidEnd, 10);
    if (pidEnd != rest.c_str() + dot || pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      std::filesystem::remove(entry->path(), ignored);
    }
  }
}

// Makes the rename itself durable (the folder's entry), not only the file's content.
void syncFolder(const std::filesystem::path& path) {
  const std::filesystem::path folder = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

void syncFile(const std::filesystem::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw std::runtime_error(path.string() + ": cannot reopen to sync: " + std::strerror(errno));
  int result = ::fsync(fd);
  int savedErrno = errno;
  ::close(fd);
  if (result != 0) throw std::runtime_error(path.string() + ": fsync failed: " + std::strerror(savedErrno));
}

}  // namespace

void setAtomicWriteObserver(AtomicWriteObserver observer) { writeObserver.store(observer); }

void writeFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write) {
  removeStaleTemporaries(path);
  const std::filesystem::path temporary = temporaryPathFor(path);
  try {
    {
      std::ofstream stream(temporary, std::ios::binary | std::ios::trunc);
      if (!stream) {
        throw std::runtime_error(path.string() + ": cannot create file in '" + path.parent_path().string() +
                                 "': " + std::strerror(errno));
      }
      report(path, AtomicWriteStage::TemporaryCreated);
      write(stream);
      stream.flush();
      if (!stream) throw std::runtime_error(path.string() + ": write failed (disk full?)");
      stream.close();
      if (stream.fail()) throw std::runtime_error(path.string() + ": closing failed (disk full?)");
    }
    syncFile(temporary);
    report(path, AtomicWriteStage::TemporaryComplete);
    std::error_code error;
    std::filesystem::rename(temporary, path, error);
    if (error) throw std::runtime_error(path.string() + ": cannot rename temporary file: " + error.message());
    syncFolder(path);
    report(path, AtomicWriteStage::Replaced);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
}

std::string readFileBytes(const std::filesystem::path& path) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw std::runtime_error(path.string() + ": cannot open for reading: " + std::strerror(errno));
  std::ostringstream buffer;
  buffer << stream.rdbuf();
  if (stream.bad()) throw std::runtime_error(path.string() + ": read error");
  return buffer.str();
}

}  // namespace n3dmm
