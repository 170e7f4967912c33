#include "renderer/image.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "renderer/offscreen_target.h"
#include "tests/renderer/gl_test_support.h"

// The one test translation unit implementing stb_image, to read our PNGs back independently.
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb_image.h>

namespace n3dmm {
namespace {

using testing::makeSphere;

class ImageGLTest : public testing::GlTest {
 protected:
  void SetUp() override {
    GlTest::SetUp();
    directory_ = std::filesystem::temp_directory_path() /
                 ("n3dmm_image_test_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(directory_);
  }
  void TearDown() override { std::filesystem::remove_all(directory_); }

  std::filesystem::path directory_;
};

TEST_F(ImageGLTest, SavedPngReadsBackWithTheSameSizeAndPixels) {
  GpuMesh mesh;
  mesh.upload(makeSphere(1.0f, 16, 32));
  Scene scene;
  scene.items.push_back({&mesh, MeshStyle{}, glm::mat4(1.0f)});
  OrbitCamera camera;
  camera.frame(mesh.bounds(), 90.0f / 70.0f);
  // An odd width checks that rows are not padded.
  const Image image = renderOffscreen(*renderer(), scene, camera, 91, 70);
  const std::filesystem::path path = directory_ / "sphere.png";
  savePng(path, image);

  int width = 0, height = 0, channels = 0;
  stbi_uc* decoded = stbi_load(path.c_str(), &width, &height, &channels, 4);
  ASSERT_NE(decoded, nullptr) << stbi_failure_reason();
  EXPECT_EQ(width, 91);
  EXPECT_EQ(height, 70);
  EXPECT_EQ(channels, 4);
  const std::vector<uint8_t> pixels(decoded, decoded + 91 * 70 * 4);
  stbi_image_free(decoded);
  EXPECT_EQ(pixels, image.pixels);
  // Top row first in both: the top-left pixel is the light end of the gradient.
  EXPECT_GT(pixels[0], pixels[4 * 91 * 69]);
  // Nothing but the PNG is left in the directory (the temporary file was renamed).
  EXPECT_EQ(
      std::distance(std::filesystem::directory_iterator(directory_), std::filesystem::directory_iterator()),
      1);
}

TEST_F(ImageGLTest, SavePngRejectsInconsistentImagesAndMissingDirectories) {
  Image empty;
  EXPECT_THROW(savePng(directory_ / "empty.png", empty), std::runtime_error);
  Image wrongSize;
  wrongSize.width = 4;
  wrongSize.height = 4;
  wrongSize.pixels.assign(4 * 4 * 3, 0);
  try {
    savePng(directory_ / "wrong.png", wrongSize);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("wrong.png"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("48 bytes"), std::string::npos) << error.what();
  }
  Image fine;
  fine.width = 2;
  fine.height = 2;
  fine.pixels.assign(16, 200);
  EXPECT_THROW(savePng(directory_ / "no" / "such" / "dir.png", fine), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(directory_ / "empty.png"));
  EXPECT_FALSE(std::filesystem::exists(directory_ / "wrong.png"));
}

}  // namespace
}  // namespace n3dmm
