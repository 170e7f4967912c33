// The explorer window end to end under Xvfb: the real panels driven by injected mouse input, the scene
// rendered offscreen and checked by its pixels, and the scripted command line.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>

#include "app/explorer/explorer_app.h"
#include "model/data/synthetic_dataset.h"
#include "model/format/checkpoint.h"
#include "model/geometry/mesh_hierarchy.h"
#include "model/latent/latent_gan.h"
#include "model/latent/latent_sampling.h"
#include "tests/model/io/export_test_support.h"

// The explorer test translation unit implementing stb_image, to read the window's PNGs back independently.
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb_image.h>

namespace n3dmm {
namespace {

// Pixels of the scene area that differ from the background gradient (which is constant along a row, so
// each row's colour is read at the scene's right edge, away from meshes and the colour bar).
double coverage(const Image& image, int x0, int x1, int y0, int y1) {
  size_t covered = 0, total = 0;
  for (int y = y0; y < y1; ++y) {
    const uint8_t* background = image.pixel(image.width - 2, y);
    for (int x = x0; x < x1; ++x) {
      const uint8_t* p = image.pixel(x, y);
      int difference = 0;
      for (int c = 0; c < 3; ++c) difference = std::max(difference, std::abs(int(p[c]) - int(background[c])));
      covered += difference > 12;
      ++total;
    }
  }
  return total ? static_cast<double>(covered) / static_cast<double>(total) : 0.0;
}

size_t differingPixels(const Image& a, const Image& b) {
  size_t count = 0;
  for (size_t i = 0; i + 3 < a.pixels.size() && i + 3 < b.pixels.size(); i += 4) {
    int difference = 0;
    for (int c = 0; c < 3; ++c) difference = std::max(difference, std::abs(int(a.pixels[i + c]) - int(b.pixels[i + c])));
    count += difference > 12;
  }
  return count;
}

Image loadPng(const std::filesystem::path& path) {
  int width = 0, height = 0, channels = 0;
  stbi_uc* decoded = stbi_load(path.c_str(), &width, &height, &channels, 4);
  Image image;
  if (!decoded) {
    ADD_FAILURE() << path << ": " << stbi_failure_reason();
    return image;
  }
  image.width = width;
  image.height = height;
  image.pixels.assign(decoded, decoded + static_cast<size_t>(width) * static_cast<size_t>(height) * 4);
  stbi_image_free(decoded);
  return image;
}

class ExplorerWindowGLTest : public ::testing::Test {
 protected:
  void open(int height = 800, const std::string& view = {}, int width = 1280) {
    ExplorerOptions options;
    options.frames = 1;  // scripted: hidden window, settings left alone
    options.width = width;
    options.height = height;
    options.view = view;
    app_ = std::make_unique<ExplorerApp>(options);
    for (int i = 0; i < 3; ++i) app_->frame(1.0 / 60);
  }
  void frame() { app_->frame(1.0 / 60); }
  // Presses and releases a key (with Ctrl held, if asked), one frame each, the pointer resting over the scene.
  void press(int key, bool ctrl = false) {
    const ScreenRect area = app_->ui().sceneArea();
    const float x = area.x + 0.5f * area.width, y = area.y + 0.5f * area.height;
    app_->setInjectedInput(InjectedInput{x, y, false, false, 0, key, ctrl});
    frame();
    app_->setInjectedInput(InjectedInput{x, y, false, false, 0, 0, false});
  }
  void pressWithCtrl(int key) { press(key, true); }
  ItemRect item(const std::string& key) {
    const auto found = app_->ui().items().find(key);
    if (!found) ADD_FAILURE() << "no widget '" << key << "' was drawn in the last frame";
    return found.value_or(ItemRect{});
  }
  void pointer(ImVec2 at, bool down) {
    app_->setInjectedInput(InjectedInput{at.x, at.y, down, false, 0});
    frame();
  }
  // Scrolls the side panel with the mouse wheel (over its left margin, outside any list) until the widget
  // is on screen, as a user would.
  void reveal(const std::string& key) {
    const float bottom = static_cast<float>(app_->windowSize().y) - 8.0f;
    const float top = app_->ui().sceneArea().y + 8.0f;
    for (int attempt = 0; attempt < 60; ++attempt) {
      const auto found = app_->ui().items().find(key);
      if (found && found->min.y >= top && found->max.y <= bottom) return;
      const float wheel = found && found->min.y < top ? 1.0f : -1.0f;
      app_->setInjectedInput(InjectedInput{3.0f, 0.5f * (top + bottom), false, false, wheel});
      frame();
    }
    ADD_FAILURE() << "could not scroll '" << key << "' into view";
  }
  void click(const std::string& key) {
    reveal(key);
    const ImVec2 at = item(key).centre();
    pointer(at, false);
    pointer(at, true);
    pointer(at, false);
  }
  void drag(ImVec2 from, ImVec2 to) {
    pointer(from, false);
    pointer(from, true);
    pointer(ImVec2(0.5f * (from.x + to.x), 0.5f * (from.y + to.y)), true);
    pointer(to, true);
    pointer(to, false);
  }
  // The scene's pixel rectangle (the part right of the side panel, below the menu bar).
  std::array<int, 4> scene(const Image& image) const {
    const ScreenRect area = app_->ui().sceneArea();
    return {static_cast<int>(area.x) + 2, image.width - 40, static_cast<int>(area.y) + 2, image.height - 2};
  }
  // A fresh folder made the current directory, where the file dialogs start when no folder was used before;
  // TearDown goes back and removes it.
  std::filesystem::path enterScratchFolder(const std::string& name) {
    scratch_ = std::filesystem::temp_directory_path() / ("n3dmm-ui-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(scratch_);
    std::filesystem::create_directories(scratch_);
    previousDirectory_ = std::filesystem::current_path();
    std::filesystem::current_path(scratch_);
    return scratch_;
  }
  void TearDown() override {
    if (scratch_.empty()) return;
    std::filesystem::current_path(previousDirectory_);
    std::filesystem::remove_all(scratch_);
  }
  std::unique_ptr<ExplorerApp> app_;
  std::filesystem::path scratch_, previousDirectory_;
};

TEST_F(ExplorerWindowGLTest, DefaultModelRendersAndCoversASensibleShareOfTheScene) {
  open();
  ASSERT_TRUE(app_->explorer().hasModel());
  EXPECT_EQ(app_->explorer().model().vertexCount(), 6402u);
  const Image image = app_->screenshot();
  EXPECT_EQ(image.width, app_->framebufferSize().x);
  const auto [x0, x1, y0, y1] = scene(image);
  const double share = coverage(image, x0, x1, y0, y1);
  EXPECT_GT(share, 0.15) << "the face should fill a good part of the scene";
  EXPECT_LT(share, 0.85);
  // The side panel is drawn too: its left part is not the scene's gradient.
  EXPECT_GT(coverage(image, 5, x0 - 10, y0, y1), 0.05);
}

TEST_F(ExplorerWindowGLTest, HeatmapShowsTheColourMapAndItsBar) {
  open(800, "heatmap");
  app_->explorer().viewSet().heatmap().colourMap = ColourMap::Turbo;
  app_->explorer().viewSet().heatmapChanged();
  frame();
  const Image image = app_->screenshot();
  // The colour bar: 18 pixels wide at the scene's right edge, top = the map's high end.
  const ScreenRect area = app_->ui().sceneArea();
  const int barX = static_cast<int>(area.x + area.width - 24 - 9);
  const float height = std::min(260.0f, area.height * 0.5f);
  const float top = area.y + 0.5f * (area.height - height);
  for (float t : {0.1f, 0.5f, 0.9f}) {
    const int y = static_cast<int>(top + (1.0f - t) * height);
    const auto expected = colourAt(ColourMap::Turbo, t);
    const uint8_t* p = image.pixel(barX, y);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], expected[c] * 255.0f, 24.0f) << "t " << t << " channel " << c;
  }
  // The face itself is coloured by errors: mostly turbo's cool blues and greens, not the skin tone.
  const auto [x0, x1, y0, y1] = scene(image);
  size_t cool = 0, covered = 0;
  for (int y = y0; y < y1; y += 2) {
    for (int x = x0; x < x1 - 60; x += 2) {
      const uint8_t* p = image.pixel(x, y);
      const uint8_t* background = image.pixel(image.width - 2, y);
      if (std::abs(int(p[0]) - int(background[0])) + std::abs(int(p[2]) - int(background[2])) < 30) continue;
      ++covered;
      cool += p[2] > p[0] || p[1] > p[0];
    }
  }
  ASSERT_GT(covered, 1000u);
  EXPECT_GT(static_cast<double>(cool) / static_cast<double>(covered), 0.5);
}

// A fixed range below the largest error: a triangle in the map's top colour over the bar marks it; the
// automatic range reaches the largest error and needs none. The View panel reads each view's mean error.
TEST_F(ExplorerWindowGLTest, AFixedRangeBelowTheLargestErrorIsMarkedOverTheBar) {
  open(800, "heatmap");
  frame();
  EXPECT_FALSE(app_->ui().items().find("view/over-range"));
  reveal("view/mean-error/network");
  EXPECT_TRUE(app_->ui().items().find("view/mean-error/network")) << "no mean error readout";
  app_->explorer().viewSet().heatmap().colourMap = ColourMap::Turbo;
  app_->explorer().viewSet().heatmap().automaticRange = false;
  app_->explorer().viewSet().heatmap().low = 0.0f;
  app_->explorer().viewSet().heatmap().high = 0.05f;
  app_->explorer().viewSet().heatmapChanged();
  frame();
  frame();
  const std::optional<ItemRect> mark = app_->ui().items().find("view/over-range");
  ASSERT_TRUE(mark) << "no over-range mark";
  const Image image = app_->screenshot();
  const float scale = static_cast<float>(image.width) / static_cast<float>(app_->windowSize().x);
  const uint8_t* p = image.pixel(static_cast<int>(mark->centre().x * scale), static_cast<int>((mark->max.y - 3) * scale));
  const auto top = colourAt(ColourMap::Turbo, 1.0f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], top[c] * 255.0f, 24.0f) << "channel " << c;
}

TEST_F(ExplorerWindowGLTest, SideBySideShowsThreeMeshes) {
  open(800, "side-by-side");
  ASSERT_EQ(app_->viewports().size(), 3u);
  const Image image = app_->screenshot();
  const int height = image.height;
  for (const Viewport& viewport : app_->viewports()) {
    const int top = height - viewport.y - viewport.height;
    const double share = coverage(image, viewport.x + 2, viewport.x + viewport.width - 2, top + 30, top + viewport.height - 2);
    EXPECT_GT(share, 0.05) << "viewport at x " << viewport.x;
  }
}

TEST_F(ExplorerWindowGLTest, ChangingTheCodeChangesTheImage) {
  open();
  const Image before = app_->screenshot();
  app_->explorer().latent().setCodeText(app_->explorer().latent().codeText());  // same code: same picture
  frame();
  EXPECT_LT(differingPixels(before, app_->screenshot()), 50u);
  app_->explorer().latent().setSliderValue(0, 3.0f);
  frame();
  EXPECT_GT(differingPixels(before, app_->screenshot()), 500u);
}

TEST_F(ExplorerWindowGLTest, TheMixtureButtonDrawsANewHeadIntoTheSliders) {
  open();
  const std::vector<float> before = app_->explorer().latent().code();
  const Image image = app_->screenshot();
  reveal("operations/sample-mixture");
  click("operations/sample-mixture");
  frame();
  EXPECT_NE(app_->explorer().latent().code(), before);
  EXPECT_GT(differingPixels(image, app_->screenshot()), 500u);
}

TEST_F(ExplorerWindowGLTest, TheLatentGanButtonAppearsForAFileWithOneAndDrawsANewHead) {
  open();
  reveal("operations/sample-mixture");
  EXPECT_FALSE(app_->ui().items().find("operations/sample-latent-gan")) << "the bundled model has no latent GAN";
  // The bundled model with a latent GAN trained briefly on draws of its codes' Gaussian.
  Checkpoint checkpoint = app_->explorer().model().checkpoint();
  const LatentStatistics& statistics = checkpoint.autoencoder->latentStatistics;
  LatentGanOptions options;
  options.steps = 100;
  checkpoint.autoencoder->latentGan =
      trainLatentGan(gaussianSamples(statistics.mean, statistics.covariance, 256, 5), options);
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "n3dmm-explorer-gltest-latent-gan.n3dmm";
  saveCheckpoint(file, checkpoint);
  ASSERT_TRUE(app_->ui().openModel(file)) << app_->ui().pendingError();
  std::filesystem::remove(file);
  frame();
  const std::vector<float> before = app_->explorer().latent().code();
  const Image image = app_->screenshot();
  click("operations/sample-latent-gan");
  frame();
  EXPECT_NE(app_->explorer().latent().code(), before);
  EXPECT_GT(differingPixels(image, app_->screenshot()), 500u);
}

TEST_F(ExplorerWindowGLTest, ALoadErrorShowsAMessageAndKeepsThePreviousModel) {
  open();
  const std::vector<float> code = app_->explorer().latent().code();
  const std::filesystem::path bad = std::filesystem::temp_directory_path() / "n3dmm-explorer-gltest-bad.n3dmm";
  { std::ofstream(bad) << "N3DMM but not really"; }
  EXPECT_FALSE(app_->ui().openModel(bad));
  std::filesystem::remove(bad);
  EXPECT_NE(app_->ui().pendingError().find("Could not open"), std::string::npos);
  frame();
  frame();
  ASSERT_TRUE(app_->explorer().hasModel());
  EXPECT_EQ(app_->explorer().latent().code(), code);
  click("error/ok");
  EXPECT_TRUE(app_->ui().pendingError().empty());
  const Image image = app_->screenshot();
  const auto [x0, x1, y0, y1] = scene(image);
  EXPECT_GT(coverage(image, x0, x1, y0, y1), 0.15);
}

TEST_F(ExplorerWindowGLTest, DraggingALatentSliderMovesTheCodeAndTheFace) {
  open();
  const Image before = app_->screenshot();
  reveal("latent/slider/0");
  const ItemRect slider = item("latent/slider/0");
  drag(ImVec2(slider.centre().x, slider.centre().y),
       ImVec2(slider.min.x + 0.9f * (slider.max.x - slider.min.x), slider.centre().y));
  EXPECT_GT(app_->explorer().latent().sliderValue(0), 1.5f);
  EXPECT_TRUE(app_->explorer().latent().canUndo()) << "a finished drag is one undo step";
  EXPECT_GT(differingPixels(before, app_->screenshot()), 500u);
}

TEST_F(ExplorerWindowGLTest, DraggingASliderOrTheCameraDrawsALargeMeshAsItsLighterSurfaceUntilReleased) {
  // The bundled model's 12,824 triangles are over a budget of 5,000: its first coarse level is within it.
  ExplorerOptions options;
  options.frames = 1;
  options.width = 1280;
  options.height = 800;
  options.dragTriangles = 5000;
  app_ = std::make_unique<ExplorerApp>(options);
  for (int i = 0; i < 3; ++i) frame();
  const MeshHierarchy& hierarchy = app_->explorer().model().checkpoint().hierarchy;
  const size_t full = hierarchy.levels[0].mesh.triangles.size(), lighter = lighterSurface(hierarchy, 5000).size();
  ASSERT_GT(lighter, 0u);
  ASSERT_LT(lighter, full / 2);
  EXPECT_EQ(app_->statistics().trianglesDrawn, full);

  reveal("latent/slider/0");
  const ItemRect slider = item("latent/slider/0");
  const ImVec2 from = slider.centre(), to(slider.min.x + 0.9f * (slider.max.x - slider.min.x), from.y);
  pointer(from, false);
  EXPECT_EQ(app_->statistics().trianglesDrawn, full) << "hovering is no drag";
  pointer(from, true);
  pointer(to, true);
  EXPECT_EQ(app_->statistics().trianglesDrawn, lighter);
  EXPECT_EQ(app_->statistics().lighterFrames, 2);
  pointer(to, false);
  EXPECT_EQ(app_->statistics().trianglesDrawn, full) << "the release frame is drawn in full";
  EXPECT_GT(app_->explorer().latent().sliderValue(0), 1.5f);

  // Orbiting the camera is a drag too; a screenshot taken meanwhile is in full.
  const ScreenRect area = app_->ui().sceneArea();
  const ImVec2 centre(area.x + 0.5f * area.width, area.y + 0.5f * area.height);
  pointer(centre, false);
  pointer(centre, true);
  pointer(ImVec2(centre.x + 40, centre.y), true);
  EXPECT_EQ(app_->statistics().trianglesDrawn, lighter);
  const Image during = app_->sceneImage();
  pointer(ImVec2(centre.x + 40, centre.y), false);
  EXPECT_EQ(differingPixels(during, app_->sceneImage()), 0u) << "the scene image is the full mesh, drag or not";

  // Switched off in the View section: every frame in full.
  app_->ui().display().lighterWhileDragging = false;
  const int before = app_->statistics().lighterFrames;
  drag(centre, ImVec2(centre.x - 40, centre.y));
  EXPECT_EQ(app_->statistics().lighterFrames, before);
  EXPECT_EQ(app_->statistics().trianglesDrawn, full);
}

TEST(ExplorerLighterSurfaceGLTest, TheBundledModelIsAlwaysDrawnInFullUnderTheDefaultBudget) {
  ExplorerOptions options;
  options.frames = 1;
  options.width = 1280;
  options.height = 800;
  ExplorerApp app(options);
  for (int i = 0; i < 3; ++i) app.frame(1.0 / 60);
  const ScreenRect area = app.ui().sceneArea();
  const float x = area.x + 0.5f * area.width, y = area.y + 0.5f * area.height;
  for (float dx : {0.0f, 20.0f, 40.0f}) {
    app.setInjectedInput(InjectedInput{x + dx, y, true, false, 0});
    app.frame(1.0 / 60);
  }
  EXPECT_EQ(app.statistics().lighterFrames, 0);
  EXPECT_EQ(app.statistics().trianglesDrawn, app.explorer().model().checkpoint().templateMesh.triangles.size());
}

TEST_F(ExplorerWindowGLTest, ACodeOutsideTheTrainingCodesIsFlaggedUnderTheSliders) {
  open();
  reveal("latent/distance");
  EXPECT_FALSE(app_->ui().items().find("latent/outside-training")) << "the mean code is flagged";
  app_->explorer().latent().setSliderBasis(SliderBasis::Principal);
  app_->explorer().latent().setSliderValue(5, 4.0f);
  frame();
  reveal("latent/outside-training");
  EXPECT_TRUE(app_->ui().items().find("latent/outside-training")) << "4 sigma along pc 5 is not flagged";
  reveal("latent/reset");
  click("latent/reset");
  reveal("latent/distance");
  EXPECT_FALSE(app_->ui().items().find("latent/outside-training")) << "the flag stays after reset";
}

TEST_F(ExplorerWindowGLTest, ASavedCameraViewBringsBackTheSameImage) {
  open();
  click("view/camera");
  app_->camera().rotate(0.6f, 0.25f);
  app_->camera().zoom(1.3f);
  frame();
  click("view/camera/save");
  ASSERT_NE(app_->ui().notice().find("Saved the camera view 'front'"), std::string::npos) << app_->ui().notice();
  frame();
  // The 3D scene alone: the side panel's hover highlights and the notice differ from click to click.
  const Image saved = app_->sceneImage();
  const OrbitCamera savedCamera = app_->camera();
  click("view/reset-camera");
  EXPECT_GT(differingPixels(saved, app_->sceneImage()), 2000u) << "the reset camera shows the same image";
  click("view/camera/go/front");
  frame();
  EXPECT_EQ(app_->camera().yaw(), savedCamera.yaw());
  EXPECT_EQ(app_->camera().pitch(), savedCamera.pitch());
  EXPECT_EQ(app_->camera().distance(), savedCamera.distance());
  EXPECT_EQ(app_->camera().target(), savedCamera.target());
  EXPECT_EQ(differingPixels(saved, app_->sceneImage()), 0u);
  click("view/camera/delete/front");
  frame();
  EXPECT_FALSE(app_->ui().items().find("view/camera/go/front"));
}

TEST_F(ExplorerWindowGLTest, TheInterfaceScaleFromTheViewMenuScalesTextAndWidgets) {
  open();
  reveal("latent/reset");
  const float before = item("latent/reset").max.y - item("latent/reset").min.y;
  const auto clickAt = [&](const std::string& key) {
    const ImVec2 at = item(key).centre();
    pointer(at, false);
    pointer(at, true);
    pointer(at, false);
  };
  clickAt("menu/view");
  pointer(item("menu/view/scale").centre(), false);  // the submenu opens on hover
  frame();
  clickAt("menu/view/scale/200");
  frame();
  reveal("latent/reset");
  const float after = item("latent/reset").max.y - item("latent/reset").min.y;
  EXPECT_NEAR(after / before, 2.0f, 0.15f) << before << " -> " << after;
}

TEST_F(ExplorerWindowGLTest, PressingResetReturnsToTheMean) {
  open();
  app_->explorer().latent().setSliderValue(2, 2.0f);
  app_->explorer().latent().setSliderValue(7, -1.0f);
  app_->explorer().latent().commitEdit();  // as the slider does when a drag ends
  frame();
  click("latent/reset");
  EXPECT_EQ(app_->explorer().latent().code(), app_->explorer().latent().gaussian().mean);
  click("latent/undo");
  EXPECT_NEAR(app_->explorer().latent().sliderValue(7), -1.0f, 1e-4);
}

TEST_F(ExplorerWindowGLTest, ChoosingTwoMeshesAndInterpolating) {
  open();
  click("dataset/sample/0");
  ASSERT_TRUE(app_->explorer().samples().selected().has_value());
  click("dataset/interpolation-from");
  click("dataset/sample/3");
  click("dataset/interpolation-to");
  const auto& interpolation = app_->explorer().operations().interpolation();
  ASSERT_TRUE(interpolation.from && interpolation.to);
  EXPECT_EQ(interpolation.from->index, 0u);
  EXPECT_EQ(interpolation.to->index, 3u);
  reveal("operations/alpha");
  const ItemRect alpha = item("operations/alpha");
  drag(alpha.centre(), ImVec2(alpha.min.x + 0.25f * (alpha.max.x - alpha.min.x), alpha.centre().y));
  const float a = interpolation.alpha;
  EXPECT_GT(a, 0.05f);
  EXPECT_LT(a, 0.45f);
  const std::vector<float> z0 = app_->explorer().samples().code({SampleSplit::Bundled, 0});
  const std::vector<float> z3 = app_->explorer().samples().code({SampleSplit::Bundled, 3});
  const std::vector<float>& code = app_->explorer().latent().code();
  for (size_t i = 0; i < z0.size(); ++i) EXPECT_NEAR(code[i], z0[i] + a * (z3[i] - z0[i]), 1e-4);
  click("operations/play");
  EXPECT_TRUE(interpolation.playing);
  const float before = interpolation.alpha;
  for (int i = 0; i < 10; ++i) frame();
  EXPECT_NE(interpolation.alpha, before);
}

// File > Screenshot... and the View panel's button save the view as the scripted screenshot shows it: not
// the frame that still draws the Save dialog, and without the pointer's hover highlight.
TEST_F(ExplorerWindowGLTest, ScreenshotFromTheUiEqualsTheScriptedScreenshotWithoutTheDialog) {
  const std::filesystem::path folder = enterScratchFolder("screenshot");
  open();
  reveal("view/screenshot");
  pointer(ImVec2(-100, -100), false);  // no pointer in the window: the state the scripted screenshot shows
  frame();
  const Image scripted = app_->screenshot();

  click("view/screenshot");
  frame();  // the dialog's first frame places it; aim at where it settled
  ASSERT_TRUE(app_->ui().items().find("browser/confirm")) << "the Save dialog did not open";
  click("browser/confirm");
  const std::filesystem::path saved = folder / "n3dmm-screenshot.png";
  EXPECT_FALSE(std::filesystem::exists(saved)) << "taken in the frame that still drew the dialog";
  frame();
  ASSERT_TRUE(std::filesystem::exists(saved)) << "the screenshot was not written in the frame after Save; notice: "
                                               << app_->ui().notice() << "; dialog still open: "
                                               << app_->ui().items().find("browser/confirm").has_value();
  EXPECT_EQ(app_->ui().notice(), "Saved the screenshot to " + saved.string());

  const Image fromUi = loadPng(saved);
  ASSERT_EQ(fromUi.width, scripted.width);
  ASSERT_EQ(fromUi.height, scripted.height);
  EXPECT_EQ(differingPixels(fromUi, scripted), 0u) << "the saved picture is not the view";
}

// Side by side shows two reconstructions' errors; the Export section asks whose heatmap to write, and the
// file holds that view's errors (here the network's, not the PCA view's that the first view with errors is).
TEST_F(ExplorerWindowGLTest, ExportFromTheUiWritesTheNetworksHeatmapInMetres) {
  const std::filesystem::path folder = enterScratchFolder("heatmap-export");
  open(800, "side-by-side");
  click("export/with-heatmap");
  click("export/heatmap-of/pca");
  click("export/heatmap-of/network");
  click("export/mesh");
  frame();
  click("browser/confirm");
  const std::filesystem::path written = folder / "n3dmm-mesh.glb";
  ASSERT_TRUE(std::filesystem::exists(written)) << app_->ui().pendingError();
  EXPECT_EQ(app_->ui().notice(), "Wrote " + written.string());

  const std::vector<MeshView>& views = app_->explorer().viewSet().views();
  ASSERT_EQ(views.size(), 3u);
  ASSERT_EQ(views[2].title, "network");
  const tinygltf::Model model = testing::loadGltf(written);
  const tinygltf::Primitive& primitive = model.meshes.at(0).primitives.at(0);
  const std::vector<float> errors = testing::gltfFloats(model, primitive.attributes.at("_ERROR"));
  EXPECT_EQ(errors, views[2].errors);
  EXPECT_NE(errors, views[1].errors) << "the PCA view's errors were written";
  const std::vector<float> positions = testing::gltfFloats(model, primitive.attributes.at("POSITION"));
  ASSERT_EQ(positions.size(), views[2].positions.size());
  for (size_t i = 0; i < positions.size(); i += 97) {
    EXPECT_FLOAT_EQ(positions[i], static_cast<float>(views[2].positions[i] * 0.001)) << "not in metres at " << i;
  }
}

// At 1024 x 640 the scene is narrow: the view titles wrap inside their own views and stay clear of each
// other and of the colour bar, with three views and with the fourth a moved code adds.
TEST_F(ExplorerWindowGLTest, SideBySideLabelsDoNotOverlapInASmallWindow) {
  open(640, "side-by-side", 1024);
  for (int views : {3, 4}) {
    if (views == 4) {
      app_->explorer().latent().setSliderValue(0, 2.0f);
      frame();
    }
    frame();
    ASSERT_EQ(app_->explorer().viewSet().views().size(), static_cast<size_t>(views));
    const auto rects = app_->viewports().size();
    ASSERT_EQ(rects, static_cast<size_t>(views));
    const std::optional<ItemRect> bar = app_->ui().items().find("view/colour-bar");
    ASSERT_TRUE(bar) << "no colour bar drawn";
    std::vector<ItemRect> titles;
    for (int i = 0; i < views; ++i) {
      const std::optional<ItemRect> title = app_->ui().items().find("view/title/" + std::to_string(i));
      ASSERT_TRUE(title) << "view " << i << " has no title";
      titles.push_back(*title);
    }
    const auto overlap = [](const ItemRect& a, const ItemRect& b) {
      return a.min.x < b.max.x && b.min.x < a.max.x && a.min.y < b.max.y && b.min.y < a.max.y;
    };
    const float sceneRight = app_->ui().viewArea().x + app_->ui().viewArea().width;
    for (int i = 0; i < views; ++i) {
      EXPECT_FALSE(overlap(titles[static_cast<size_t>(i)], *bar)) << views << " views: title " << i << " under the bar";
      EXPECT_LE(titles[static_cast<size_t>(i)].max.x, sceneRight + 0.5f) << views << " views: title " << i;
      for (int j = i + 1; j < views; ++j) {
        EXPECT_FALSE(overlap(titles[static_cast<size_t>(i)], titles[static_cast<size_t>(j)]))
            << views << " views: titles " << i << " and " << j << " overlap";
      }
    }
  }
}

// F1 shows the mouse and keys over the scene and hides them again; the Help menu offers the same.
TEST_F(ExplorerWindowGLTest, F1ShowsAndHidesTheMouseAndKeys) {
  open();
  frame();
  const Image before = app_->screenshot();
  EXPECT_FALSE(app_->ui().helpShown());
  EXPECT_FALSE(app_->ui().items().find("help/table"));
  press(290);  // GLFW_KEY_F1
  frame();
  EXPECT_TRUE(app_->ui().helpShown());
  ASSERT_TRUE(app_->ui().items().find("help/table")) << "the help window drew no table";
  const ItemRect table = *app_->ui().items().find("help/table");
  EXPECT_GT(table.max.y - table.min.y, 100.0f) << "a dozen rows of controls";
  EXPECT_GT(differingPixels(app_->screenshot(), before), 5000u) << "the help window is not on screen";
  press(290);
  frame();
  EXPECT_FALSE(app_->ui().helpShown());
  EXPECT_FALSE(app_->ui().items().find("help/table"));
}

// Choosing a folder: one click on a subfolder picks it for "Use this folder" (it used to give the folder
// shown, its parent), and the folder's files are listed for orientation.
TEST_F(ExplorerWindowGLTest, ATurntableFromTheViewSectionWritesTheSceneGoingOnceRound) {
  const std::filesystem::path folder = enterScratchFolder("turntable");
  open();
  const Image start = app_->sceneImage();
  const float yaw = app_->camera().yaw();
  click("view/turntable");
  frame();
  click("browser/confirm");  // the folder the dialog opened in
  EXPECT_NE(app_->ui().notice().find("Wrote 36 turntable frames to " + folder.string()), std::string::npos)
      << app_->ui().notice() << app_->ui().pendingError();
  EXPECT_EQ(app_->camera().yaw(), yaw) << "the camera is left where it was";
  size_t written = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) written += entry.path().extension() == ".png";
  EXPECT_EQ(written, 36u);
  // Frame 0 is the scene as it was, without the interface; every frame after it has turned further.
  const Image first = loadPng(folder / "turntable-000.png");
  ASSERT_EQ(first.width, start.width);
  ASSERT_EQ(first.height, start.height);
  EXPECT_EQ(differingPixels(first, start), 0u);
  Image previous = first;
  for (int k = 1; k < 36; k += 5) {
    char name[32];
    std::snprintf(name, sizeof name, "turntable-%03d.png", k);
    const Image turned = loadPng(folder / name);
    EXPECT_GT(differingPixels(previous, turned), 5000u) << name;
    previous = turned;
  }
  EXPECT_EQ(differingPixels(app_->sceneImage(), start), 0u) << "the view after the turntable is not the one before";
}

TEST_F(ExplorerWindowGLTest, ChoosingAFolderTakesTheOneClickedAndListsItsFiles) {
  const std::filesystem::path folder = enterScratchFolder("choose-folder");
  std::filesystem::create_directories(folder / "scans");
  std::ofstream(folder / "notes.txt") << "not a dataset\n";
  open();
  click("dataset/open");
  frame();
  EXPECT_TRUE(app_->ui().items().find("browser/file/notes.txt")) << "the folder's files are not listed";
  click("browser/dir/scans");
  click("browser/confirm");
  app_->ui().datasetLoader().waitUntilEnded();
  frame();
  const std::string error = app_->ui().pendingError();
  EXPECT_NE(error.find("Could not open the dataset " + (folder / "scans").string()), std::string::npos) << error;
}

// Opening a dataset reads it in the background: the window draws its progress and can cancel it. The test
// holds the load half way through (its own load function), so nothing depends on how fast the disk is.
TEST_F(ExplorerWindowGLTest, ADatasetOpensInTheBackgroundWithItsProgressAndCanBeCancelled) {
  const std::filesystem::path folder = enterScratchFolder("open-dataset");
  const Dataset heads = generateSyntheticDataset(SyntheticDatasetOptions().withSubjects(1).withFrames(10));
  writeNeural3dmmDataset(folder / "heads", heads.templateMesh, heads.attributeNames, heads.train, heads.test);
  open();
  std::promise<void> reachedHalf, released;
  const std::shared_future<void> release = released.get_future().share();
  app_->ui().datasetLoader().setLoadFunction([&](const DatasetSource& source, const DatasetProgress& progress) {
    progress(0.5, "train.npy");
    reachedHalf.set_value();
    release.wait();
    progress(0.75, "test.npy");  // where a cancelled load stops
    return loadDataset(source, progress);
  });
  const auto chooseHeads = [&] {
    click("dataset/open");
    frame();
    click("browser/dir/heads");
    click("browser/confirm");
  };
  chooseHeads();
  reachedHalf.get_future().wait();
  frame();
  ASSERT_TRUE(app_->ui().items().find("dataset/loading")) << "no progress while the dataset is read";
  EXPECT_TRUE(app_->ui().datasetLoader().busy());
  click("dataset/loading/cancel");
  released.set_value();
  app_->ui().datasetLoader().waitUntilEnded();
  frame();
  EXPECT_FALSE(app_->explorer().samples().hasDataset());
  EXPECT_NE(app_->ui().notice().find("Stopped opening the dataset"), std::string::npos) << app_->ui().notice();
  EXPECT_FALSE(app_->ui().items().find("dataset/loading"));

  app_->ui().datasetLoader().setLoadFunction(loadDataset);
  chooseHeads();
  app_->ui().datasetLoader().waitUntilEnded();
  frame();
  ASSERT_TRUE(app_->explorer().samples().hasDataset()) << app_->ui().pendingError();
  EXPECT_EQ(app_->explorer().samples().count(SampleSplit::Test), heads.test.count);
  EXPECT_NE(app_->ui().notice().find("Opened the dataset " + (folder / "heads").string()), std::string::npos)
      << app_->ui().notice();
}

// The Train panel end to end: a run started by a click trains in the background while frames go on, the
// viewer follows its snapshots, and closing the window asks first, then stops, saves and lets it close.
TEST_F(ExplorerWindowGLTest, CtrlQQuitsAsTheMenuSays) {
  open();
  frame();
  ASSERT_FALSE(app_->ui().requests().quit);
  pressWithCtrl('Q');
  EXPECT_TRUE(app_->ui().requests().quit) << "Ctrl+Q did not ask the window to close";
  frame();
  EXPECT_FALSE(app_->ui().requests().quit) << "the key stayed down after its release";
  pressWithCtrl('W');
  EXPECT_FALSE(app_->ui().requests().quit) << "another Ctrl shortcut quit";
}

TEST_F(ExplorerWindowGLTest, TrainingFromThePanelFollowsTheRunAndClosingAsksToStopAndSave) {
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("n3dmm-train-panel-" + std::to_string(::getpid()));
  std::filesystem::remove_all(folder);
  SyntheticDatasetOptions data;
  data.subjects = 1;
  data.framesPerSequence = 12;
  data.expressions = {"mouth_open", "eyebrow", "high_smile", "mouth_side"};
  const Dataset dataset = generateSyntheticDataset(data);
  writeNeural3dmmDataset(folder / "data", dataset.templateMesh, dataset.attributeNames, dataset.train, dataset.test);

  open();
  TrainingSession& session = app_->ui().training();
  TrainingForm& form = session.form();
  form.generateDefaultDataset = false;
  form.datasetFolder = (folder / "data").string();
  form.latentSize = 8;
  form.untilConvergence = false;
  form.epochs = 1000;
  form.threads = 1;
  form.output = (folder / "run.n3dmm").string();
  const Image before = app_->screenshot();

  click("train/header");
  click("train/start");
  ASSERT_TRUE(session.active()) << app_->ui().pendingError();
  for (int i = 0; i < 3000 && app_->explorer().latent().size() != 8; ++i) frame();
  ASSERT_EQ(app_->explorer().latent().size(), 8) << "the viewer did not follow the run";
  EXPECT_NE(app_->explorer().modelName().find("training: run.n3dmm"), std::string::npos);
  item("train/progress");
  EXPECT_GT(differingPixels(before, app_->screenshot()), 1000u) << "the snapshot's face looks like the bundled one";

  EXPECT_FALSE(app_->ui().mayClose()) << "a window with a run in progress closed without asking";
  frame();
  click("close/stop-and-quit");
  for (int i = 0; i < 3000 && !app_->ui().requests().quit; ++i) frame();
  EXPECT_TRUE(app_->ui().requests().quit);
  EXPECT_EQ(session.state(), TrainerState::Stopped) << session.message();
  EXPECT_TRUE(app_->ui().mayClose());
  EXPECT_NO_THROW(MorphableModel::load(folder / "run.n3dmm"));
  app_.reset();
  std::filesystem::remove_all(folder);
}

int runExplorer(const std::string& arguments, std::string& output) {
  const std::string command = std::string(N3DMM_EXPLORER) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buffer{};
  size_t read = 0;
  while ((read = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) output.append(buffer.data(), read);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ExplorerCommandLineGLTest, ScriptedScreenshotAndErrors) {
  const std::filesystem::path png = std::filesystem::temp_directory_path() / "n3dmm-explorer-cli-test.png";
  std::filesystem::remove(png);
  std::string output;
  EXPECT_EQ(runExplorer("--view side-by-side --sample bundled:1 --frames 2 --screenshot " + png.string(), output), 0)
      << output;
  EXPECT_TRUE(std::filesystem::exists(png));
  std::filesystem::remove(png);
  output.clear();
  EXPECT_EQ(runExplorer("--sample test:3 --frames 1", output), 1);  // no dataset open
  EXPECT_NE(output.find("no dataset is open"), std::string::npos) << output;
  output.clear();
  EXPECT_EQ(runExplorer("/nonexistent.n3dmm --frames 1", output), 1);
  EXPECT_NE(output.find("nonexistent"), std::string::npos) << output;
  output.clear();
  EXPECT_EQ(runExplorer("--z \"1, 2\" --frames 1", output), 1);
  EXPECT_NE(output.find("expected 16 values"), std::string::npos) << output;
  output.clear();
  EXPECT_EQ(runExplorer("--bogus", output), 1);
  output.clear();
  EXPECT_EQ(runExplorer("--bench-frames 40", output), 0) << output;
  EXPECT_NE(output.find("p95"), std::string::npos) << output;
  output.clear();
  EXPECT_EQ(runExplorer("--bench-training default --frames 1", output), 1);
  EXPECT_NE(output.find("--bench-training needs --bench-frames or --bench-idle"), std::string::npos) << output;
  output.clear();
  EXPECT_EQ(runExplorer("--bench-idle 1", output), 0) << output;
  EXPECT_NE(output.find("idle window for 1 s"), std::string::npos) << output;
  output.clear();
  // A run that cannot start fails the benchmark with the run's message.
  EXPECT_EQ(runExplorer("--bench-idle 1 --bench-training /nonexistent-data", output), 1);
  EXPECT_NE(output.find("nonexistent-data"), std::string::npos) << output;
}

}  // namespace
}  // namespace n3dmm
