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

TEST(ExplorerSettingsTest, CameraViewsAndTheInterfaceScaleRoundTripExactly) {
  const std::filesystem::path directory = scratch("views");
  std::filesystem::remove_all(directory);
  ExplorerSettings settings;
  settings.uiScale = 1.5f;
  CameraView profile;
  profile.name = "  left profile ";
  profile.yaw = 1.5707963f;
  profile.pitch = -0.1234567f;
  profile.distance = 412.75f;
  profile.fieldOfView = 0.5235988f;
  profile.target[1] = 31.25f;
  settings.saveCameraView(profile);
  CameraView front;
  front.name = "front";
  settings.saveCameraView(front);
  profile.name = "left profile";
  profile.distance = 300.0f;
  settings.saveCameraView(profile);  // same name (after trimming): replaced in place
  ASSERT_EQ(settings.cameraViews.size(), 2u);
  EXPECT_EQ(settings.cameraViews[0].name, "left profile");
  EXPECT_EQ(settings.cameraViews[0].distance, 300.0f);
  EXPECT_THROW(settings.saveCameraView(CameraView{}), std::invalid_argument);
  CameraView piped;
  piped.name = "a|b";
  EXPECT_THROW(settings.saveCameraView(piped), std::invalid_argument);

  settings.save(directory / "settings.txt");
  const ExplorerSettings loaded = ExplorerSettings::load(directory / "settings.txt");
  EXPECT_EQ(loaded.uiScale, 1.5f);
  ASSERT_EQ(loaded.cameraViews.size(), 2u);
  const CameraView* back = loaded.cameraView("left profile");
  ASSERT_NE(back, nullptr);
  EXPECT_EQ(back->yaw, profile.yaw);
  EXPECT_EQ(back->pitch, profile.pitch);
  EXPECT_EQ(back->distance, 300.0f);
  EXPECT_EQ(back->fieldOfView, profile.fieldOfView);
  EXPECT_EQ(back->target[1], 31.25f);
  EXPECT_NE(loaded.cameraView("front"), nullptr);
  EXPECT_EQ(loaded.cameraView("back"), nullptr);

  // Broken lines are skipped, the rest still loads.
  {
    std::ofstream out(directory / "settings.txt", std::ios::app);
    out << "camera_view = half | 1 | 2\n"
        << "camera_view = negative | 0 | 0 | -5 | 0.5 | 0 | 0 | 0\n"
        << "camera_view = nan | 0 | nan | 5 | 0.5 | 0 | 0 | 0\n"
        << "ui_scale = 40\n";
  }
  const ExplorerSettings again = ExplorerSettings::load(directory / "settings.txt");
  EXPECT_EQ(again.cameraViews.size(), 2u);
  EXPECT_EQ(again.uiScale, 1.5f);
  ExplorerSettings edited = again;
  edited.removeCameraView("front");
  ASSERT_EQ(edited.cameraViews.size(), 1u);
  EXPECT_EQ(edited.cameraViews[0].name, "left profile");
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
