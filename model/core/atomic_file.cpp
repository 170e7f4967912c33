#include "model/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace n3dmm {
namespace {

std::filesystem::path temporaryPathFor(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  std::string name = "." + path.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                     std::to_string(counter.fetch_add(1));
  return path.parent_path() / name;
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

void writeFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write) {
  const std::filesystem::path temporary = temporaryPathFor(path);
  try {
    {
      std::ofstream stream(temporary, std::ios::binary | std::ios::trunc);
      if (!stream) {
        throw std::runtime_error(path.string() + ": cannot create file in '" + path.parent_path().string() +
                                 "': " + std::strerror(errno));
      }
      write(stream);
      stream.flush();
      if (!stream) throw std::runtime_error(path.string() + ": write failed (disk full?)");
      stream.close();
      if (stream.fail()) throw std::runtime_error(path.string() + ": closing failed (disk full?)");
    }
    syncFile(temporary);
    std::error_code error;
    std::filesystem::rename(temporary, path, error);
    if (error) throw std::runtime_error(path.string() + ": cannot rename temporary file: " + error.message());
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
