// Atomic writes: the file appears complete or not at all, and temporaries of killed writers are cleaned.
#include "model/core/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace n3dmm {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() / ("n3dmm-atomic-" + std::to_string(::getpid()) + "-" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path folder_;
};

TEST_F(AtomicFileTest, AFailingWriterLeavesTheOldFileAndNoTemporary) {
  const fs::path file = folder_ / "data.bin";
  writeFileAtomically(file, [](std::ostream& out) { out << "old"; });
  EXPECT_THROW(writeFileAtomically(file,
                                   [](std::ostream& out) {
                                     out << "half of the new";
                                     throw std::runtime_error("the writer failed");
                                   }),
               std::runtime_error);
  EXPECT_EQ(readFileBytes(file), "old");
  size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(folder_)) entries += entry.is_regular_file();
  EXPECT_EQ(entries, 1u);
}

TEST_F(AtomicFileTest, TemporariesOfDeadWritersGoAndThoseOfLiveOnesStay) {
  const fs::path file = folder_ / "model.n3dmm";
  // Process ids never exceed 2^22 on Linux: 999999999 is a writer that no longer exists.
  const fs::path dead = folder_ / ".model.n3dmm.tmp.999999999.3";
  const fs::path live = folder_ / (".model.n3dmm.tmp." + std::to_string(::getppid()) + ".0");
  const fs::path other = folder_ / ".other.n3dmm.tmp.999999999.0";
  for (const fs::path& path : {dead, live, other}) std::ofstream(path) << "partial";
  writeFileAtomically(file, [](std::ostream& out) { out << "complete"; });
  EXPECT_EQ(readFileBytes(file), "complete");
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live)) << "a temporary of a running process was removed";
  EXPECT_TRUE(fs::exists(other)) << "another file's temporary was removed";
}

}  // namespace
}  // namespace n3dmm
