#pragma once
// Draws meshes with soft three-point lighting over a gradient background into the bound framebuffer:
// the one drawing path shared by offscreen pictures and the explorer window.
#include <array>
#include <glm/glm.hpp>
#include <vector>

#include "model/geometry/mesh.h"
#include "renderer/gl_objects.h"
#include "renderer/gpu_mesh.h"
#include "renderer/orbit_camera.h"
#include "renderer/render_style.h"
#include "renderer/shader_program.h"
#include "renderer/viewport.h"

namespace n3dmm {

struct SceneItem {
  const GpuMesh* mesh = nullptr;  // not owned; must outlive the draw
  MeshStyle style;
  glm::mat4 model{1.0f};  // object to world
};

struct Scene {
  std::vector<SceneItem> items;

  // Union of the items' bounds in world space (each box's corners moved by its model matrix); empty
  // meshes are skipped, and a scene of none gives the zero box.
  BoundingBox bounds() const;
};

class SceneRenderer {
 public:
  SceneRenderer();  // compiles the shaders; needs a current OpenGL 3.3 context

  // Fills the viewport with the gradient and resets its depth to the far plane, so it also serves as
  // the per-viewport clear.
  void drawBackground(const Background& background, const Viewport& viewport) const;
  // The same gradient drawn after the scene, only where nothing was drawn (depth still at the far plane);
  // the caller has cleared the depth. Cheaper where a software rasteriser shades every pixel.
  void drawBackgroundBehindScene(const Background& background, const Viewport& viewport) const;
  // Draws the items seen by the camera into the viewport, depth-tested against what is there.
  void drawScene(const Scene& scene, const OrbitCamera& camera, const Viewport& viewport) const;

 private:
  void drawGradient(const Background& background, const Viewport& viewport, GLenum depthFunction,
                    bool writeDepth) const;

  // Smooth, flat, smooth with the wireframe overlay, flat with it.
  std::array<ShaderProgram, 4> meshPrograms_;
  ShaderProgram backgroundProgram_;
  GlVertexArray emptyVertexArray_;  // the core profile draws only with a vertex array bound
};

}  // namespace n3dmm
