#include "renderer/orbit_camera.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace n3dmm {
namespace {

const float maxPitch = glm::radians(89.0f);
const glm::vec3 worldUp(0.0f, 1.0f, 0.0f);
// Fraction of the view the framed box may fill along its tighter axis.
const float frameFill = 0.9f;

}  // namespace

glm::vec3 OrbitCamera::forward() const {
  const glm::vec3 fromTarget(std::cos(pitch_) * std::sin(yaw_), std::sin(pitch_),
                             std::cos(pitch_) * std::cos(yaw_));
  return -fromTarget;
}

glm::vec3 OrbitCamera::eye() const {
  return target_ - distance_ * forward();
}

glm::mat4 OrbitCamera::viewMatrix() const {
  return glm::lookAt(eye(), target_, worldUp);
}

glm::mat4 OrbitCamera::projectionMatrix(float aspect) const {
  // A near plane proportional to the distance keeps the depth ratio far/near bounded (about 100 for a
  // framed scene), so 24-bit depth has precision to spare; the far plane clears the whole scene.
  const float nearPlane = 0.02f * distance_;
  const float farPlane = distance_ + 3.0f * sceneRadius_;
  return glm::perspective(fieldOfView_, aspect, nearPlane, farPlane);
}

void OrbitCamera::frame(const BoundingBox& box, float aspect) {
  const glm::vec3 low(box.min[0], box.min[1], box.min[2]);
  const glm::vec3 high(box.max[0], box.max[1], box.max[2]);
  target_ = 0.5f * (low + high);
  const float radius = 0.5f * glm::length(high - low);
  setSceneRadius(radius);

  const glm::vec3 f = forward();
  const glm::vec3 right = glm::normalize(glm::cross(f, worldUp));
  const glm::vec3 up = glm::cross(right, f);
  const float tanHalfY = std::tan(0.5f * fieldOfView_) * frameFill;
  const float tanHalfX = std::tan(0.5f * fieldOfView_) * std::max(aspect, 1e-3f) * frameFill;
  // Each corner q (relative to the target) must satisfy |x| <= tanHalfX * depth and |y| <= tanHalfY *
  // depth, where depth = distance + dot(q, f): solve for the smallest distance meeting all eight.
  float required = 0.0f;
  for (int corner = 0; corner < 8; ++corner) {
    const glm::vec3 q((corner & 1 ? high.x : low.x) - target_.x, (corner & 2 ? high.y : low.y) - target_.y,
                      (corner & 4 ? high.z : low.z) - target_.z);
    const float depthOffset = glm::dot(q, f);
    const float fitX = std::abs(glm::dot(q, right)) / tanHalfX - depthOffset;
    const float fitY = std::abs(glm::dot(q, up)) / tanHalfY - depthOffset;
    required = std::max(required, std::max(fitX, fitY));
  }
  setDistance(std::max(required, sceneRadius_ * 0.1f));
}

void OrbitCamera::rotate(float deltaYaw, float deltaPitch) {
  yaw_ = std::remainder(yaw_ + deltaYaw, 2.0f * glm::pi<float>());
  setPitch(pitch_ + deltaPitch);
}

void OrbitCamera::pan(float dx, float dy) {
  const glm::vec3 f = forward();
  const glm::vec3 right = glm::normalize(glm::cross(f, worldUp));
  const glm::vec3 up = glm::cross(right, f);
  const float visibleHeight = 2.0f * distance_ * std::tan(0.5f * fieldOfView_);
  target_ -= (dx * right + dy * up) * visibleHeight;
}

void OrbitCamera::zoom(float factor) {
  if (factor > 0.0f && std::isfinite(factor)) setDistance(distance_ / factor);
}

void OrbitCamera::setDistance(float distance) {
  const float minimum = 1e-4f * sceneRadius_;
  distance_ = std::isfinite(distance) ? std::max(distance, minimum) : distance_;
}

void OrbitCamera::setPitch(float pitch) {
  pitch_ = std::clamp(pitch, -maxPitch, maxPitch);
}

void OrbitCamera::setFieldOfView(float fieldOfView) {
  fieldOfView_ = std::clamp(fieldOfView, glm::radians(1.0f), glm::radians(170.0f));
}

void OrbitCamera::setSceneRadius(float radius) {
  // A single point or empty mesh still gets a usable camera.
  sceneRadius_ = (std::isfinite(radius) && radius > 0.0f) ? radius : 1.0f;
}

}  // namespace n3dmm
