#pragma once
// Files the package installs beside the programs, found from where the running program is.
#include <filesystem>
#include <string>

namespace n3dmm {

// bin/../share/n3dmm/NAME next to the running executable when that file exists (an installed package, any
// prefix), else fallback (the source tree's copy, for programs run from the build folder).
std::filesystem::path installedDataFile(const std::string& name, const std::filesystem::path& fallback);

}  // namespace n3dmm
