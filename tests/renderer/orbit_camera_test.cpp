#include "renderer/orbit_camera.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/gtc/constants.hpp>

namespace n3dmm {
namespace {

// Camera maths needs no context; the suite lives with the renderer's tests.
glm::vec3 project(const OrbitCamera& camera, float aspect, const glm::vec3& point) {
  const glm::vec4 clip = camera.projectionMatrix(aspect) * camera.viewMatrix() * glm::vec4(point, 1.0f);
  return glm::vec3(clip) / clip.w;
}

TEST(OrbitCameraGLTest, DefaultLooksDownMinusZAtTheTarget) {
  OrbitCamera camera;
  camera.setTarget({1.0f, 2.0f, 3.0f});
  camera.setDistance(5.0f);
  const glm::vec3 eye = camera.eye();
  EXPECT_NEAR(eye.x, 1.0f, 1e-5f);
  EXPECT_NEAR(eye.y, 2.0f, 1e-5f);
  EXPECT_NEAR(eye.z, 8.0f, 1e-5f);
  const glm::vec4 target = camera.viewMatrix() * glm::vec4(1.0f, 2.0f, 3.0f, 1.0f);
  EXPECT_NEAR(target.x, 0.0f, 1e-5f);
  EXPECT_NEAR(target.y, 0.0f, 1e-5f);
  EXPECT_NEAR(target.z, -5.0f, 1e-5f);
  const glm::vec3 centre = project(camera, 1.5f, {1.0f, 2.0f, 3.0f});
  EXPECT_NEAR(centre.x, 0.0f, 1e-5f);
  EXPECT_GT(centre.z, -1.0f);
  EXPECT_LT(centre.z, 1.0f);
}

TEST(OrbitCameraGLTest, YawAndPitchOrbitTheTarget) {
  OrbitCamera camera;
  camera.setDistance(2.0f);
  camera.setYaw(glm::half_pi<float>());
  EXPECT_NEAR(camera.eye().x, 2.0f, 1e-5f);  // yaw 90 degrees: seen from +x
  camera.setYaw(0.0f);
  camera.setPitch(glm::radians(30.0f));
  EXPECT_NEAR(camera.eye().y, 1.0f, 1e-5f);  // pitch up: above the target, looking down
  EXPECT_NEAR(glm::length(camera.eye()), 2.0f, 1e-5f);
  camera.rotate(0.0f, glm::radians(200.0f));
  EXPECT_NEAR(camera.pitch(), glm::radians(89.0f), 1e-5f);
  camera.rotate(0.0f, -glm::radians(400.0f));
  EXPECT_NEAR(camera.pitch(), -glm::radians(89.0f), 1e-5f);
  // Near the pole the view matrix stays well defined.
  const glm::mat4 view = camera.viewMatrix();
  for (int i = 0; i < 16; ++i) EXPECT_TRUE(std::isfinite(view[i / 4][i % 4]));
}

TEST(OrbitCameraGLTest, FrameFitsTheBoxTightly) {
  BoundingBox box;
  box.min = {-10.0f, 20.0f, -3.0f};
  box.max = {30.0f, 50.0f, 5.0f};
  for (float yaw : {0.0f, 0.4f, 2.0f}) {
    for (float aspect : {0.5f, 1.0f, 2.5f}) {
      OrbitCamera camera;
      camera.setYaw(yaw);
      camera.setPitch(0.2f);
      camera.frame(box, aspect);
      EXPECT_NEAR(camera.target().x, 10.0f, 1e-4f);
      EXPECT_NEAR(camera.target().y, 35.0f, 1e-4f);
      float extent = 0.0f;
      for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 p(corner & 1 ? box.max[0] : box.min[0], corner & 2 ? box.max[1] : box.min[1],
                          corner & 4 ? box.max[2] : box.min[2]);
        const glm::vec3 ndc = project(camera, aspect, p);
        EXPECT_LE(std::abs(ndc.x), 0.9f + 1e-4f) << "yaw " << yaw << " aspect " << aspect;
        EXPECT_LE(std::abs(ndc.y), 0.9f + 1e-4f) << "yaw " << yaw << " aspect " << aspect;
        EXPECT_GT(ndc.z, -1.0f);
        EXPECT_LT(ndc.z, 1.0f);
        extent = std::max({extent, std::abs(ndc.x), std::abs(ndc.y)});
      }
      EXPECT_NEAR(extent, 0.9f, 1e-3f) << "yaw " << yaw << " aspect " << aspect;
    }
  }
}

TEST(OrbitCameraGLTest, FrameOfADegenerateBoxGivesAUsableCamera) {
  OrbitCamera camera;
  camera.frame(BoundingBox{}, 1.0f);
  EXPECT_GT(camera.distance(), 0.0f);
  EXPECT_TRUE(std::isfinite(camera.projectionMatrix(1.0f)[0][0]));
}

TEST(OrbitCameraGLTest, PanMovesTheSceneWithThePointer) {
  OrbitCamera camera;
  camera.setDistance(4.0f);
  camera.pan(0.25f, 0.0f);
  // A quarter of the viewport height to the right is half a unit of NDC y-range (2) at aspect 1.
  const glm::vec3 origin = project(camera, 1.0f, {0.0f, 0.0f, 0.0f});
  EXPECT_NEAR(origin.x, 0.5f, 1e-4f);
  EXPECT_NEAR(origin.y, 0.0f, 1e-4f);
  camera.pan(-0.25f, -0.1f);
  EXPECT_NEAR(project(camera, 1.0f, {0.0f, 0.0f, 0.0f}).y, -0.2f, 1e-4f);
}

TEST(OrbitCameraGLTest, ZoomDividesTheDistanceAndIgnoresNonsense) {
  OrbitCamera camera;
  camera.setDistance(8.0f);
  camera.zoom(2.0f);
  EXPECT_FLOAT_EQ(camera.distance(), 4.0f);
  camera.zoom(0.0f);
  camera.zoom(-3.0f);
  camera.zoom(std::nanf(""));
  EXPECT_FLOAT_EQ(camera.distance(), 4.0f);
  camera.zoom(1e30f);
  EXPECT_GT(camera.distance(), 0.0f);
}

}  // namespace
}  // namespace n3dmm
