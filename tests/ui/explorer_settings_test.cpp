#include "ui/explorer_settings.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "ui/latent_history.h"

namespace n3dmm {
namespace {

std::filesystem::path scratch(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("n3dmm-settings-" + std::to_string(::getpid()) + "-" + name);
}

TEST(ExplorerSettingsTest, RoundTripsAndKeepsRecentFilesUniqueNewestFirst) {
  const std::filesystem::path directory = scratch("roundtrip");
  std::filesystem::remove_all(directory);
  ExplorerSettings settings;
  settings.windowWidth = 1600;
  settings.colourMap = "turbo";
  settings.addRecentModel("/models/a.n3dmm");
  settings.addRecentModel("/models/b.n3dmm");
  settings.addRecentModel("/models/a.n3dmm");
  for (int i = 0; i < 20; ++i) settings.addRecentModel("/models/m" + std::to_string(i) + ".n3dmm");
  settings.addRecentModel("/models/b.n3dmm");
  ASSERT_EQ(settings.recentModels.size(), ExplorerSettings::kMaxRecent);
  EXPECT_EQ(settings.recentModels[0], "/models/b.n3dmm");
  EXPECT_EQ(settings.recentModels[1], "/models/m19.n3dmm");
  settings.save(directory / "nested" / "settings.txt");
  const ExplorerSettings loaded = ExplorerSettings::load(directory / "nested" / "settings.txt");
  EXPECT_EQ(loaded.windowWidth, 1600);
  EXPECT_EQ(loaded.colourMap, "turbo");
  EXPECT_EQ(loaded.recentModels, settings.recentModels);
  std::filesystem::remove_all(directory);
}

TEST(ExplorerSettingsTest, MissingOrGarbledFilesGiveDefaults) {
  const ExplorerSettings missing = ExplorerSettings::load(scratch("missing") / "none.txt");
  EXPECT_EQ(missing.windowWidth, 1280);
  const std::filesystem::path file = scratch("garbled.txt");
  {
    std::ofstream out(file);
    out << "window_width = -5\nwindow_height = banana\n= x\nnoequals\nunknown = 3\npanel_width = 500\n";
  }
  const ExplorerSettings garbled = ExplorerSettings::load(file);
  EXPECT_EQ(garbled.windowWidth, 1280);
  EXPECT_EQ(garbled.windowHeight, 800);
  EXPECT_EQ(garbled.panelWidth, 500.0f);
  std::filesystem::remove(file);
}

TEST(ExplorerSettingsTest, ConfigDirectoryFollowsTheEnvironment) {
  ::setenv("N3DMM_CONFIG_DIR", "/tmp/own-config", 1);
  EXPECT_EQ(ExplorerSettings::configDirectory(), "/tmp/own-config");
  ::unsetenv("N3DMM_CONFIG_DIR");
  ::setenv("XDG_CONFIG_HOME", "/tmp/xdg", 1);
  EXPECT_EQ(ExplorerSettings::configDirectory(), "/tmp/xdg/n3dmm");
  ::unsetenv("XDG_CONFIG_HOME");
}

TEST(LatentHistoryTest, DropsTheRedoBranchAndRespectsCapacity) {
  LatentHistory history(3);
  history.reset({0});
  history.record({1});
  history.record({1});  // unchanged: no entry
  history.record({2});
  EXPECT_EQ(history.size(), 3u);
  EXPECT_EQ(history.undo(), std::vector<float>{1});
  history.record({5});
  EXPECT_FALSE(history.canRedo());
  history.record({6});  // over capacity: the oldest goes
  EXPECT_EQ(history.size(), 3u);
  EXPECT_EQ(history.undo(), std::vector<float>{5});
  EXPECT_EQ(history.undo(), std::vector<float>{1});
  EXPECT_FALSE(history.canUndo());
}

}  // namespace
}  // namespace n3dmm
