#include "renderer/scene_renderer.h"

#include <algorithm>
#include <glm/gtc/matrix_inverse.hpp>

#include "renderer/gl_state_guard.h"

namespace n3dmm {
namespace {

const char* const meshVertexShader = R"glsl(
#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 vertexColour;

uniform mat4 modelView;
uniform mat4 projection;
uniform mat3 normalMatrix;

out VertexData {
  vec3 viewPosition;
  vec3 viewNormal;
  vec3 colour;
} vertexOut;

void main() {
  vec4 viewPosition = modelView * vec4(position, 1.0);
  vertexOut.viewPosition = viewPosition.xyz;
  vertexOut.viewNormal = normalMatrix * normal;
  vertexOut.colour = vertexColour;
  gl_Position = projection * viewPosition;
}
)glsl";

// Adds what a fragment cannot know alone: the triangle's own normal (flat shading) and the window-space
// distance to each edge (single-pass wireframe after Baerentzen et al., "Single-pass Wireframe
// Rendering", SIGGRAPH 2006), which gives lines of constant pixel width without a second pass.
const char* const meshGeometryShader = R"glsl(
#version 330 core
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

uniform vec2 viewportSize;

in VertexData {
  vec3 viewPosition;
  vec3 viewNormal;
  vec3 colour;
} vertexIn[];

out FragmentData {
  vec3 viewPosition;
  vec3 viewNormal;
  vec3 colour;
  noperspective vec3 edgeDistance;
  flat vec3 faceNormal;
} fragmentOut;

vec2 windowPosition(int i) {
  return 0.5 * viewportSize * gl_in[i].gl_Position.xy / gl_in[i].gl_Position.w;
}

void main() {
  // Triangles crossing the eye plane have no meaningful window positions; they get no wireframe.
  vec3 heights = vec3(1e6);
  if (gl_in[0].gl_Position.w > 0.0 && gl_in[1].gl_Position.w > 0.0 && gl_in[2].gl_Position.w > 0.0) {
    vec2 p0 = windowPosition(0);
    vec2 p1 = windowPosition(1);
    vec2 p2 = windowPosition(2);
    float doubleArea = abs((p1.x - p0.x) * (p2.y - p0.y) - (p1.y - p0.y) * (p2.x - p0.x));
    vec3 edgeLengths = max(vec3(length(p2 - p1), length(p2 - p0), length(p1 - p0)), vec3(1e-6));
    heights = doubleArea / edgeLengths;
  }
  vec3 doubleAreaNormal = cross(vertexIn[1].viewPosition - vertexIn[0].viewPosition,
                                vertexIn[2].viewPosition - vertexIn[0].viewPosition);
  float normalLength = length(doubleAreaNormal);
  vec3 faceNormal = normalLength > 0.0 ? doubleAreaNormal / normalLength : vec3(0.0, 0.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    fragmentOut.viewPosition = vertexIn[i].viewPosition;
    fragmentOut.viewNormal = vertexIn[i].viewNormal;
    fragmentOut.colour = vertexIn[i].colour;
    fragmentOut.edgeDistance = vec3(0.0);
    fragmentOut.edgeDistance[i] = heights[i];
    fragmentOut.faceNormal = faceNormal;
    gl_Position = gl_in[i].gl_Position;
    EmitVertex();
  }
  EndPrimitive();
}
)glsl";

// Blinn-Phong under a studio three-point light set fixed in view space (key upper left, cool fill from
// the right, rim from behind) plus a sky/ground ambient, so no surface facing the camera goes black.
// Lighting is computed in linear space and written as sRGB.
const char* const meshFragmentShader = R"glsl(
#version 330 core
in FragmentData {
  vec3 viewPosition;
  vec3 viewNormal;
  vec3 colour;
  noperspective vec3 edgeDistance;
  flat vec3 faceNormal;
} fragmentIn;

uniform vec3 materialColour;
uniform bool useVertexColours;
uniform bool flatShading;
uniform bool wireframe;
uniform vec3 wireframeColour;
uniform float wireframeWidth;
uniform float specularStrength;
uniform float shininess;

out vec4 fragmentColour;

const vec3 lightDirections[3] = vec3[3](normalize(vec3(-0.45, 0.60, 0.65)),
                                        normalize(vec3(0.70, 0.00, 0.55)),
                                        normalize(vec3(0.15, 0.55, -0.80)));
const vec3 lightColours[3] = vec3[3](vec3(1.00, 0.96, 0.90) * 1.00,
                                     vec3(0.80, 0.88, 1.00) * 0.28,
                                     vec3(1.00, 1.00, 1.00) * 0.50);
const vec3 skyAmbient = vec3(0.19, 0.20, 0.22);
const vec3 groundAmbient = vec3(0.09, 0.085, 0.08);

vec3 toLinear(vec3 srgb) { return pow(clamp(srgb, 0.0, 1.0), vec3(2.2)); }
vec3 toSrgb(vec3 linear) { return pow(clamp(linear, 0.0, 1.0), vec3(1.0 / 2.2)); }

void main() {
  vec3 n = flatShading ? fragmentIn.faceNormal : normalize(fragmentIn.viewNormal);
  // Open meshes show their inside: light it as a surface facing the camera.
  if (!gl_FrontFacing) n = -n;
  vec3 toEye = normalize(-fragmentIn.viewPosition);
  vec3 albedo = toLinear(useVertexColours ? fragmentIn.colour : materialColour);

  vec3 linear = albedo * mix(groundAmbient, skyAmbient, 0.5 + 0.5 * n.y);
  for (int i = 0; i < 3; ++i) {
    float diffuse = max(dot(n, lightDirections[i]), 0.0);
    vec3 halfway = normalize(lightDirections[i] + toEye);
    float highlight = diffuse > 0.0 ? pow(max(dot(n, halfway), 0.0), shininess) : 0.0;
    linear += lightColours[i] * (albedo * diffuse + specularStrength * highlight);
  }
  vec3 colour = toSrgb(linear);

  if (wireframe) {
    // Box-filtered coverage of a line wireframeWidth pixels wide centred on the nearest edge.
    vec3 edges = fragmentIn.edgeDistance;
    float distance = min(edges.x, min(edges.y, edges.z));
    float coverage = clamp(0.5 * wireframeWidth + 0.5 - distance, 0.0, 1.0);
    colour = mix(colour, wireframeColour, coverage);
  }
  fragmentColour = vec4(colour, 1.0);
}
)glsl";

// One triangle larger than the viewport, at the far plane.
const char* const backgroundVertexShader = R"glsl(
#version 330 core
out float height;
void main() {
  vec2 corner = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  height = 0.5 * (corner.y + 1.0);
  gl_Position = vec4(corner, 1.0, 1.0);
}
)glsl";

const char* const backgroundFragmentShader = R"glsl(
#version 330 core
in float height;
uniform vec3 topColour;
uniform vec3 bottomColour;
out vec4 fragmentColour;
void main() { fragmentColour = vec4(mix(bottomColour, topColour, clamp(height, 0.0, 1.0)), 1.0); }
)glsl";

void useViewport(const Viewport& viewport) {
  glViewport(viewport.x, viewport.y, viewport.width, viewport.height);
}

// Settings both passes rely on; the guard of the caller restores whatever was there.
void setCommonState() {
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_FRAMEBUFFER_SRGB);  // the shaders write sRGB themselves
  glEnable(GL_MULTISAMPLE);
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);
}

}  // namespace

BoundingBox Scene::bounds() const {
  BoundingBox box;
  bool first = true;
  for (const SceneItem& item : items) {
    if (item.mesh == nullptr || item.mesh->vertexCount() == 0) continue;
    const BoundingBox& local = item.mesh->bounds();
    for (int corner = 0; corner < 8; ++corner) {
      const glm::vec4 p =
          item.model * glm::vec4(local.min[0] + (corner & 1 ? local.max[0] - local.min[0] : 0.0f),
                                 local.min[1] + (corner & 2 ? local.max[1] - local.min[1] : 0.0f),
                                 local.min[2] + (corner & 4 ? local.max[2] - local.min[2] : 0.0f), 1.0f);
      const glm::vec3 world = glm::vec3(p) / p.w;
      for (int c = 0; c < 3; ++c) {
        box.min[c] = first ? world[c] : std::min(box.min[c], world[c]);
        box.max[c] = first ? world[c] : std::max(box.max[c], world[c]);
      }
      first = false;
    }
  }
  return box;
}

SceneRenderer::SceneRenderer()
    : meshProgram_("mesh", {meshVertexShader, meshGeometryShader, meshFragmentShader}),
      backgroundProgram_("background", {backgroundVertexShader, "", backgroundFragmentShader}) {}

void SceneRenderer::drawBackground(const Background& background, const Viewport& viewport) const {
  if (viewport.width <= 0 || viewport.height <= 0) return;
  GlStateGuard guard;
  setCommonState();
  useViewport(viewport);
  // Always passing and writing the far depth makes the gradient double as the depth clear.
  glDepthFunc(GL_ALWAYS);
  glUseProgram(backgroundProgram_.id());
  backgroundProgram_.set("topColour", background.top);
  backgroundProgram_.set("bottomColour", background.bottom);
  glBindVertexArray(emptyVertexArray_.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

void SceneRenderer::drawScene(const Scene& scene, const OrbitCamera& camera, const Viewport& viewport) const {
  if (viewport.width <= 0 || viewport.height <= 0) return;
  GlStateGuard guard;
  setCommonState();
  useViewport(viewport);
  glDepthFunc(GL_LESS);
  glUseProgram(meshProgram_.id());
  const glm::mat4 view = camera.viewMatrix();
  meshProgram_.set("projection", camera.projectionMatrix(viewport.aspect()));
  meshProgram_.set("viewportSize", glm::vec2(viewport.width, viewport.height));
  for (const SceneItem& item : scene.items) {
    if (item.mesh == nullptr) continue;
    const glm::mat4 modelView = view * item.model;
    const MeshStyle& style = item.style;
    meshProgram_.set("modelView", modelView);
    meshProgram_.set("normalMatrix", glm::inverseTranspose(glm::mat3(modelView)));
    meshProgram_.set("materialColour", style.colour);
    meshProgram_.set("useVertexColours", style.useVertexColours && item.mesh->hasVertexColours());
    meshProgram_.set("flatShading", style.flatShading);
    meshProgram_.set("wireframe", style.wireframe);
    meshProgram_.set("wireframeColour", style.wireframeColour);
    meshProgram_.set("wireframeWidth", style.wireframeWidth);
    meshProgram_.set("specularStrength", style.specular);
    meshProgram_.set("shininess", std::max(style.shininess, 1.0f));
    item.mesh->draw();
  }
}

}  // namespace n3dmm
