#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/constants.hpp>
#include <vector>

#include "renderer/gpu_mesh.h"
#include "renderer/offscreen_target.h"
#include "renderer/orbit_camera.h"
#include "renderer/scene_renderer.h"
#include "tests/renderer/gl_test_support.h"

namespace n3dmm {
namespace {

using testing::backgroundAt;
using testing::coverage;
using testing::footprintCentreX;
using testing::isMeshPixel;
using testing::largestChannelDifference;
using testing::makeSphere;
using testing::makeSquare;

class OffscreenRenderGLTest : public testing::GlTest {
 protected:
  // A unit sphere at the origin seen from distance 6 straight down -z.
  static OrbitCamera sphereCamera() {
    OrbitCamera camera;
    camera.setDistance(6.0f);
    return camera;
  }

  Image renderSphere(const MeshStyle& style, int width = 200, int height = 200) {
    GpuMesh mesh;
    mesh.upload(makeSphere(1.0f, 32, 64));
    Scene scene;
    scene.items.push_back({&mesh, style, glm::mat4(1.0f)});
    return renderOffscreen(*renderer(), scene, sphereCamera(), width, height);
  }
};

TEST_F(OffscreenRenderGLTest, CentreIsMeshColouredAndCornersShowTheGradient) {
  const Image image = renderSphere(MeshStyle{}, 160, 120);
  ASSERT_EQ(image.width, 160);
  ASSERT_EQ(image.height, 120);
  ASSERT_EQ(image.pixels.size(), 160u * 120u * 4u);

  const uint8_t* centre = image.pixel(80, 60);
  EXPECT_TRUE(isMeshPixel(image, 80, 60));
  // The default material is a warm skin tone: red above green above blue, and well lit (not black).
  EXPECT_GT(centre[0], centre[1]);
  EXPECT_GT(centre[1], centre[2]);
  EXPECT_GT(centre[0], 150);
  EXPECT_EQ(centre[3], 255);

  const Background background;
  for (int x : {0, 159}) {
    EXPECT_LE(largestChannelDifference(image.pixel(x, 0), backgroundAt(background, 0, 120)), 2) << "x " << x;
    EXPECT_LE(largestChannelDifference(image.pixel(x, 119), backgroundAt(background, 119, 120)), 2)
        << "x " << x;
  }
  // The gradient runs from the light top colour to the darker bottom colour.
  for (int c = 0; c < 3; ++c) EXPECT_GT(image.pixel(0, 0)[c], image.pixel(0, 119)[c] + 40) << "channel " << c;
}

TEST_F(OffscreenRenderGLTest, SphereCoversItsProjectedDiscArea) {
  const Image image = renderSphere(MeshStyle{});
  // A sphere of radius 1 at distance 6 subtends asin(1/6); the view's half-height is tan(15 degrees).
  const double discRadius = std::tan(std::asin(1.0 / 6.0)) / std::tan(glm::radians(15.0));
  const double expected = glm::pi<double>() * discRadius * discRadius / 4.0;
  EXPECT_NEAR(coverage(image), expected, 0.03 * expected);
  // Nothing leaks into the border outside the disc.
  for (int i = 0; i < 200; ++i) {
    EXPECT_FALSE(isMeshPixel(image, i, 5));
    EXPECT_FALSE(isMeshPixel(image, 5, i));
  }
}

TEST_F(OffscreenRenderGLTest, PureRedVertexColoursRenderRed) {
  GpuMesh mesh;
  const Mesh sphere = makeSphere(1.0f, 32, 64);
  mesh.upload(sphere);
  // Black first, then red: the second call overwrites the buffer in place.
  mesh.setVertexColours(std::vector<float>(sphere.vertexCount() * 3, 0.0f).data(), sphere.vertexCount());
  std::vector<float> red;
  for (size_t v = 0; v < sphere.vertexCount(); ++v) red.insert(red.end(), {1.0f, 0.0f, 0.0f});
  mesh.setVertexColours(red.data(), sphere.vertexCount());
  MeshStyle style;
  style.useVertexColours = true;
  Scene scene;
  scene.items.push_back({&mesh, style, glm::mat4(1.0f)});
  const Image coloured = renderOffscreen(*renderer(), scene, sphereCamera(), 100, 100);
  const uint8_t* centre = coloured.pixel(50, 50);
  EXPECT_GT(centre[0], 150);
  EXPECT_GT(centre[0], 2 * centre[1] + 20);
  EXPECT_GT(centre[0], 2 * centre[2] + 20);

  // Turning the option off brings back the material colour; clearing the colours does the same.
  scene.items[0].style.useVertexColours = false;
  const Image material = renderOffscreen(*renderer(), scene, sphereCamera(), 100, 100);
  EXPECT_LT(material.pixel(50, 50)[0], 2 * material.pixel(50, 50)[1]);
  scene.items[0].style.useVertexColours = true;
  mesh.clearVertexColours();
  EXPECT_FALSE(mesh.hasVertexColours());
  const Image cleared = renderOffscreen(*renderer(), scene, sphereCamera(), 100, 100);
  EXPECT_LT(cleared.pixel(50, 50)[0], 2 * cleared.pixel(50, 50)[1]);
}

TEST_F(OffscreenRenderGLTest, UpdatingPositionsInPlaceMovesTheSilhouette) {
  GpuMesh mesh;
  Mesh sphere = makeSphere(1.0f, 32, 64);
  mesh.upload(sphere);
  Scene scene;
  scene.items.push_back({&mesh, MeshStyle{}, glm::mat4(1.0f)});
  const Image before = renderOffscreen(*renderer(), scene, sphereCamera(), 200, 200);

  for (size_t v = 0; v < sphere.vertexCount(); ++v) sphere.positions[3 * v] += 0.5f;
  mesh.updatePositions(sphere.positions.data(), sphere.vertexCount());
  EXPECT_FLOAT_EQ(mesh.bounds().min[0], -0.5f);
  const Image after = renderOffscreen(*renderer(), scene, sphereCamera(), 200, 200);

  // Half a unit at distance 6 is 0.5 * 100 / (6 tan 15 degrees) = 31 pixels at the sphere's centre plane.
  const double shift = footprintCentreX(after) - footprintCentreX(before);
  EXPECT_NEAR(shift, 50.0 / (6.0 * std::tan(glm::radians(15.0))), 3.0);
  EXPECT_TRUE(isMeshPixel(before, 60, 100));
  EXPECT_FALSE(isMeshPixel(after, 60, 100));
  EXPECT_NEAR(coverage(after), coverage(before), 0.1 * coverage(before));
}

TEST_F(OffscreenRenderGLTest, WireframeDrawsDarkEdgesOverTheSurface) {
  MeshStyle plain;
  MeshStyle wired;
  wired.wireframe = true;
  const Image without = renderSphere(plain);
  const Image with = renderSphere(wired);
  size_t meshPixels = 0;
  size_t darker = 0;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 200; ++x) {
      if (!isMeshPixel(without, x, y)) continue;
      ++meshPixels;
      if (with.pixel(x, y)[0] + 30 < without.pixel(x, y)[0]) ++darker;
    }
  }
  // 64 x 32 quads on a disc of radius 63 pixels leave a few pixels between lines: a good share of the
  // footprint is line, but not all of it.
  ASSERT_GT(meshPixels, 5000u);
  EXPECT_GT(darker, meshPixels / 10);
  EXPECT_LT(darker, meshPixels * 9 / 10);
}

TEST_F(OffscreenRenderGLTest, FlatShadingShowsFacets) {
  // On a coarse sphere flat shading gives constant colour per triangle, smooth shading does not.
  GpuMesh mesh;
  mesh.upload(makeSphere(1.0f, 6, 8));
  Scene scene;
  scene.items.push_back({&mesh, MeshStyle{}, glm::mat4(1.0f)});
  const Image smooth = renderOffscreen(*renderer(), scene, sphereCamera(), 200, 200);
  scene.items[0].style.flatShading = true;
  const Image flat = renderOffscreen(*renderer(), scene, sphereCamera(), 200, 200);
  // Count horizontal neighbours inside the footprint with exactly equal colour.
  auto equalNeighbours = [](const Image& image) {
    size_t equal = 0;
    for (int y = 60; y < 140; ++y) {
      for (int x = 60; x < 139; ++x) {
        const uint8_t* a = image.pixel(x, y);
        const uint8_t* b = image.pixel(x + 1, y);
        equal += (a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) ? 1 : 0;
      }
    }
    return equal;
  };
  EXPECT_GT(equalNeighbours(flat), 2 * equalNeighbours(smooth));
  EXPECT_TRUE(isMeshPixel(flat, 100, 100));
}

TEST_F(OffscreenRenderGLTest, BackFacesAreLitNotBlack) {
  // An open square seen from behind must look like the front, not like a hole or a black patch.
  GpuMesh mesh;
  mesh.upload(makeSquare(1.0f, 4));
  Scene scene;
  scene.items.push_back({&mesh, MeshStyle{}, glm::mat4(1.0f)});
  OrbitCamera front = sphereCamera();
  OrbitCamera back = sphereCamera();
  back.setYaw(glm::pi<float>());
  const Image frontImage = renderOffscreen(*renderer(), scene, front, 100, 100);
  const Image backImage = renderOffscreen(*renderer(), scene, back, 100, 100);
  EXPECT_TRUE(isMeshPixel(backImage, 50, 50));
  EXPECT_GT(backImage.pixel(50, 50)[0], 120);
  EXPECT_NEAR(backImage.pixel(50, 50)[0], frontImage.pixel(50, 50)[0], 60);
}

TEST_F(OffscreenRenderGLTest, TilesDrawIntoTheirViewportsOnly) {
  GpuMesh mesh;
  mesh.upload(makeSphere(1.0f, 16, 32));
  Scene scene;
  scene.items.push_back({&mesh, MeshStyle{}, glm::mat4(1.0f)});
  OrbitCamera camera;
  camera.frame(mesh.bounds(), 1.0f);
  const std::vector<Viewport> tiles = tileViewports(300, 100, 2, 2);
  OffscreenTarget target(300, 100);
  const Image image = target.render([&] {
    renderer()->drawBackground(Background{}, Viewport{0, 0, 300, 100});
    for (const Viewport& tile : tiles) renderer()->drawScene(scene, camera, tile);
  });
  EXPECT_TRUE(isMeshPixel(image, 75, 50));
  EXPECT_TRUE(isMeshPixel(image, 225, 50));
  EXPECT_FALSE(isMeshPixel(image, 150, 50));  // the seam between the tiles
  EXPECT_FALSE(isMeshPixel(image, 2, 50));
  EXPECT_FALSE(isMeshPixel(image, 297, 50));
}

TEST_F(OffscreenRenderGLTest, FramedMeshFillsMostOfTheView) {
  GpuMesh mesh;
  mesh.upload(makeSphere(3.0f, 32, 64));
  Scene scene;
  scene.items.push_back({&mesh, MeshStyle{}, glm::mat4(1.0f)});
  OrbitCamera camera;
  camera.frame(scene.bounds(), 2.0f);
  const Image image = renderOffscreen(*renderer(), scene, camera, 200, 100);
  // The box's projection fills 90% of the height, so the inscribed sphere spans most of it...
  int top = -1;
  int bottom = -1;
  for (int y = 0; y < 100; ++y) {
    if (isMeshPixel(image, 100, y)) {
      if (top < 0) top = y;
      bottom = y;
    }
  }
  EXPECT_GT(bottom - top, 55);
  // ...and never touches the border.
  for (int x = 0; x < 200; ++x) {
    EXPECT_FALSE(isMeshPixel(image, x, 0));
    EXPECT_FALSE(isMeshPixel(image, x, 99));
  }
}

TEST_F(OffscreenRenderGLTest, RenderingRestoresTheCallersGlState) {
  GpuMesh mesh;
  mesh.upload(makeSphere(1.0f, 8, 16));
  GlVertexArray callersVertexArray;
  GlBuffer callersBuffer;
  glBindVertexArray(callersVertexArray.id());
  glBindBuffer(GL_ARRAY_BUFFER, callersBuffer.id());
  glViewport(3, 4, 50, 60);
  glClearColor(0.25f, 0.5f, 0.75f, 1.0f);
  glEnable(GL_BLEND);
  glEnable(GL_SCISSOR_TEST);
  glEnable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glPixelStorei(GL_PACK_ALIGNMENT, 8);

  Scene scene;
  scene.items.push_back({&mesh, MeshStyle{}, glm::mat4(1.0f)});
  const Image image = renderOffscreen(*renderer(), scene, sphereCamera(), 64, 64);
  EXPECT_TRUE(isMeshPixel(image, 32, 32));  // the caller's scissor and culling did not leak in

  GLint value = 0;
  glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &value);
  EXPECT_EQ(static_cast<GLuint>(value), callersVertexArray.id());
  glGetIntegerv(GL_ARRAY_BUFFER_BINDING, &value);
  EXPECT_EQ(static_cast<GLuint>(value), callersBuffer.id());
  glGetIntegerv(GL_CURRENT_PROGRAM, &value);
  EXPECT_EQ(value, 0);
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &value);
  EXPECT_EQ(value, 0);
  GLint viewport[4] = {0, 0, 0, 0};
  glGetIntegerv(GL_VIEWPORT, viewport);
  EXPECT_EQ(viewport[0], 3);
  EXPECT_EQ(viewport[1], 4);
  EXPECT_EQ(viewport[2], 50);
  EXPECT_EQ(viewport[3], 60);
  GLfloat clear[4] = {0, 0, 0, 0};
  glGetFloatv(GL_COLOR_CLEAR_VALUE, clear);
  EXPECT_FLOAT_EQ(clear[1], 0.5f);
  EXPECT_TRUE(glIsEnabled(GL_BLEND));
  EXPECT_TRUE(glIsEnabled(GL_SCISSOR_TEST));
  EXPECT_TRUE(glIsEnabled(GL_CULL_FACE));
  EXPECT_FALSE(glIsEnabled(GL_DEPTH_TEST));
  glGetIntegerv(GL_DEPTH_FUNC, &value);
  EXPECT_EQ(value, GL_GREATER);
  glGetIntegerv(GL_PACK_ALIGNMENT, &value);
  EXPECT_EQ(value, 8);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));

  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glDisable(GL_BLEND);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_CULL_FACE);
  glDepthFunc(GL_LESS);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
}

TEST_F(OffscreenRenderGLTest, OffscreenTargetRejectsAbsurdSizes) {
  EXPECT_THROW(OffscreenTarget(0, 10), std::runtime_error);
  EXPECT_THROW(OffscreenTarget(10, -1), std::runtime_error);
  EXPECT_THROW(OffscreenTarget(OffscreenTarget::maxSide() + 1, 10), std::runtime_error);
  EXPECT_THROW(OffscreenTarget(OffscreenTarget::maxSide(), OffscreenTarget::maxSide()), std::runtime_error);
  try {
    OffscreenTarget target(100000, 100);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("100000 x 100"), std::string::npos) << error.what();
  }
  OffscreenTarget target(8, 8, 64);
  GLint maxSamples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
  EXPECT_LE(target.samples(), maxSamples);
  EXPECT_GE(target.samples(), std::min(4, static_cast<int>(maxSamples)));
}

}  // namespace
}  // namespace n3dmm
