#pragma once
// A camera orbiting a target point: the explorer turns mouse drags into rotate/pan/zoom, offscreen
// renders call frame() once. World up is +y; at yaw = pitch = 0 the camera looks down -z (a face looking
// along +z is seen from the front). Angles are in radians.
#include <glm/glm.hpp>

#include "model/geometry/mesh.h"

namespace n3dmm {

class OrbitCamera {
 public:
  OrbitCamera() = default;

  // Keeps yaw, pitch and field of view and sets target and distance so that the box's eight corners fit
  // in a view of that aspect ratio (width / height), with a small margin.
  void frame(const BoundingBox& box, float aspect);

  void rotate(float deltaYaw, float deltaPitch);  // pitch stays within (-89, 89) degrees
  // Moves the target in the view plane by dx, dy viewport heights at the target, so that the scene
  // follows a pointer moved right (dx > 0) and up (dy > 0).
  void pan(float dx, float dy);
  void zoom(float factor);  // divides the distance: factor > 1 moves closer; factors <= 0 are ignored

  glm::mat4 viewMatrix() const;
  // Perspective projection; the clip planes follow the distance and the size of the framed scene.
  glm::mat4 projectionMatrix(float aspect) const;
  glm::vec3 eye() const;      // camera position in world space
  glm::vec3 forward() const;  // unit direction from the eye to the target

  const glm::vec3& target() const { return target_; }
  float distance() const { return distance_; }
  float yaw() const { return yaw_; }
  float pitch() const { return pitch_; }
  float fieldOfView() const { return fieldOfView_; }  // vertical, radians
  float sceneRadius() const { return sceneRadius_; }

  void setTarget(const glm::vec3& target) { target_ = target; }
  void setDistance(float distance);  // clamped to a tiny positive minimum
  void setYaw(float yaw) { yaw_ = yaw; }
  void setPitch(float pitch);              // clamped like rotate()
  void setFieldOfView(float fieldOfView);  // clamped to [1, 170] degrees
  void setSceneRadius(float radius);       // size used for clip planes; frame() sets it

 private:
  glm::vec3 target_{0.0f, 0.0f, 0.0f};
  float distance_ = 3.0f;
  float yaw_ = 0.0f;
  float pitch_ = 0.0f;
  float fieldOfView_ = glm::radians(30.0f);
  float sceneRadius_ = 1.0f;
};

}  // namespace n3dmm
