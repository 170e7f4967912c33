// Opening a dataset in the background: the same dataset as a direct load, progress up to the end, errors
// passed on, and a cancel that stops it. Every wait is on an event the loader or the test's load reports.
#include "ui/dataset_loader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <future>
#include <mutex>
#include <vector>

#include "model/data/synthetic_dataset.h"

namespace n3dmm {
namespace {

namespace fs = std::filesystem;

class DatasetLoaderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new fs::path(fs::temp_directory_path() / ("n3dmm-loader-" + std::to_string(::getpid())));
    fs::remove_all(*folder_);
    const Dataset dataset = generateSyntheticDataset(SyntheticDatasetOptions().withSubjects(1).withFrames(10));
    writeNeural3dmmDataset(*folder_, dataset.templateMesh, dataset.attributeNames, dataset.train, dataset.test);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*folder_);
    delete folder_;
  }
  static DatasetSource source() {
    DatasetSource source;
    source.directory = *folder_;
    return source;
  }
  static fs::path* folder_;
};
fs::path* DatasetLoaderTest::folder_ = nullptr;

TEST_F(DatasetLoaderTest, ReadsWhatALoadOnThisThreadReadsAndReportsProgressToTheEnd) {
  std::mutex mutex;
  std::vector<double> fractions;
  DatasetLoader loader([&](const DatasetSource& from, const DatasetProgress& progress) {
    return loadDataset(from, [&](double fraction, const std::string& reading) {
      {
        const std::lock_guard<std::mutex> lock(mutex);
        fractions.push_back(fraction);
      }
      progress(fraction, reading);
    });
  });
  EXPECT_FALSE(loader.take());  // nothing started
  loader.start(source());
  EXPECT_TRUE(loader.busy());
  EXPECT_THROW(loader.start(source()), std::logic_error);
  loader.waitUntilEnded();
  const std::optional<Dataset> loaded = loader.take();
  ASSERT_TRUE(loaded);
  EXPECT_FALSE(loader.busy());
  const Dataset direct = loadDataset(source());
  EXPECT_EQ(loaded->train.positions, direct.train.positions);
  EXPECT_EQ(loaded->test.positions, direct.test.positions);
  EXPECT_EQ(loaded->attributeNames, direct.attributeNames);
  ASSERT_GE(fractions.size(), 2u);  // one report per position array at least
  for (size_t i = 1; i < fractions.size(); ++i) EXPECT_GE(fractions[i], fractions[i - 1]);
  EXPECT_EQ(fractions.back(), 1.0);
  EXPECT_EQ(loader.fraction(), 1.0);
  EXPECT_EQ(loader.reading(), "test.npy");
}

TEST_F(DatasetLoaderTest, AnErrorReachesTheUiThreadWithItsMessage) {
  DatasetLoader loader;
  DatasetSource missing;
  missing.directory = *folder_ / "no-such-folder";
  loader.start(missing);
  loader.waitUntilEnded();
  try {
    loader.take();
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("no-such-folder: no such directory"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(loader.busy());
  loader.start(source());  // and the loader can be used again
  loader.waitUntilEnded();
  EXPECT_TRUE(loader.take());
}

TEST_F(DatasetLoaderTest, CancellingStopsTheLoadAtItsNextReport) {
  std::promise<void> reachedHalf, released;
  std::shared_future<void> release = released.get_future().share();
  DatasetLoader loader([&](const DatasetSource& from, const DatasetProgress& progress) {
    progress(0.5, "train.npy");
    reachedHalf.set_value();
    release.wait();
    progress(0.6, "train.npy");  // throws: cancelled
    return loadDataset(from);
  });
  loader.start(source());
  reachedHalf.get_future().wait();
  EXPECT_EQ(loader.fraction(), 0.5);
  EXPECT_FALSE(loader.take()) << "taken while running";
  EXPECT_TRUE(loader.busy());
  loader.cancel();
  released.set_value();
  loader.waitUntilEnded();
  EXPECT_FALSE(loader.take());
  EXPECT_FALSE(loader.busy());
}

}  // namespace
}  // namespace n3dmm
