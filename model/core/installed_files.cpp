#include "model/core/installed_files.h"

#include <system_error>

namespace n3dmm {

std::filesystem::path installedDataFile(const std::string& name, const std::filesystem::path& fallback) {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return fallback;
  const std::filesystem::path installed = self.parent_path() / ".." / "share" / "n3dmm" / name;
  if (std::filesystem::is_regular_file(installed, error)) return installed.lexically_normal();
  return fallback;
}

}  // namespace n3dmm
