#include "renderer/scene_renderer.h"

#include <algorithm>
#include <string>
#include <glm/gtc/matrix_inverse.hpp>

#include "renderer/gl_state_guard.h"

namespace n3dmm {
namespace {

// Blinn-Phong under a studio three-point light set fixed in view space (key upper left, cool fill from
// the right, rim from behind) plus a sky/ground ambient, so no surface facing the camera goes black.
// Lighting is computed in linear space and returned as sRGB. Shared by the vertex shader (smooth shading)
// and the fragment shader (flat shading).
const char* const lightingFunctions = R"glsl(
uniform float specularStrength;
uniform float shininess;

const vec3 lightDirections[3] = vec3[3](normalize(vec3(-0.45, 0.60, 0.65)),
                                        normalize(vec3(0.70, 0.00, 0.55)),
                                        normalize(vec3(0.15, 0.55, -0.80)));
const vec3 lightColours[3] = vec3[3](vec3(1.00, 0.96, 0.90) * 1.00,
                                     vec3(0.80, 0.88, 1.00) * 0.28,
                                     vec3(1.00, 1.00, 1.00) * 0.50);
const vec3 skyAmbient = vec3(0.19, 0.20, 0.22);
const vec3 groundAmbient = vec3(0.09, 0.085, 0.08);

vec3 shade(vec3 n, vec3 viewPosition, vec3 albedo) {
  vec3 toEye = normalize(-viewPosition);
  vec3 linear = albedo * mix(groundAmbient, skyAmbient, 0.5 + 0.5 * n.y);
  for (int i = 0; i < 3; ++i) {
    float diffuse = max(dot(n, lightDirections[i]), 0.0);
    vec3 halfway = normalize(lightDirections[i] + toEye);
    float highlight = diffuse > 0.0 ? pow(max(dot(n, halfway), 0.0), shininess) : 0.0;
    linear += lightColours[i] * (albedo * diffuse + specularStrength * highlight);
  }
  return pow(clamp(linear, 0.0, 1.0), vec3(1.0 / 2.2));
}
)glsl";

// Smooth shading is lit per vertex, both sides at once (open meshes show their inside, lit as a surface
// facing the camera), and the fragment shader only picks a side: a software rasteriser (llvmpipe under
// Xvfb) pays for every fragment instruction, and the meshes have a few pixels per triangle, where
// per-vertex and per-pixel lighting look the same. Flat shading lights each fragment with its triangle's
// plane from screen-space derivatives. The geometry shader runs only for the wireframe overlay. Each
// combination is its own program (FLAT, WIREFRAME defines): llvmpipe runs both sides of a branch even on a
// uniform, which cost a third of the frame.
const char* const meshVertexShader = R"glsl(
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 vertexColour;

uniform mat4 modelView;
uniform mat4 projection;
uniform mat3 normalMatrix;
uniform vec3 materialColour;
uniform bool useVertexColours;

out Surface {
  vec3 viewPosition;
  vec3 albedo;  // linear
  vec3 frontColour;  // lit, sRGB
  vec3 backColour;
} surfaceOut;

void main() {
  vec4 viewPosition = modelView * vec4(position, 1.0);
  surfaceOut.viewPosition = viewPosition.xyz;
  surfaceOut.albedo = pow(clamp(useVertexColours ? vertexColour : materialColour, 0.0, 1.0), vec3(2.2));
#ifdef FLAT
  surfaceOut.frontColour = vec3(0.0);
  surfaceOut.backColour = vec3(0.0);
#else
  vec3 n = normalize(normalMatrix * normal);
  surfaceOut.frontColour = shade(n, viewPosition.xyz, surfaceOut.albedo);
  surfaceOut.backColour = shade(-n, viewPosition.xyz, surfaceOut.albedo);
#endif
  gl_Position = projection * viewPosition;
}
)glsl";

// Adds the window-space distance to each edge (single-pass wireframe after Baerentzen et al.,
// "Single-pass Wireframe Rendering", SIGGRAPH 2006), which gives lines of constant pixel width without a
// second pass.
const char* const wireframeGeometryShader = R"glsl(
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

uniform vec2 viewportSize;

in Surface {
  vec3 viewPosition;
  vec3 albedo;
  vec3 frontColour;
  vec3 backColour;
} surfaceIn[];

out WireframeSurface {
  vec3 viewPosition;
  vec3 albedo;
  vec3 frontColour;
  vec3 backColour;
  noperspective vec3 edgeDistance;
} surfaceOut;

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
  for (int i = 0; i < 3; ++i) {
    surfaceOut.viewPosition = surfaceIn[i].viewPosition;
    surfaceOut.albedo = surfaceIn[i].albedo;
    surfaceOut.frontColour = surfaceIn[i].frontColour;
    surfaceOut.backColour = surfaceIn[i].backColour;
    surfaceOut.edgeDistance = vec3(0.0);
    surfaceOut.edgeDistance[i] = heights[i];
    gl_Position = gl_in[i].gl_Position;
    EmitVertex();
  }
  EndPrimitive();
}
)glsl";

// With WIREFRAME it reads the geometry shader's edge distances.
const char* const meshFragmentShader = R"glsl(
#ifdef WIREFRAME
in WireframeSurface {
  vec3 viewPosition;
  vec3 albedo;
  vec3 frontColour;
  vec3 backColour;
  noperspective vec3 edgeDistance;
} surfaceIn;
uniform vec3 wireframeColour;
uniform float wireframeWidth;
#else
in Surface {
  vec3 viewPosition;
  vec3 albedo;
  vec3 frontColour;
  vec3 backColour;
} surfaceIn;
#endif

out vec4 fragmentColour;

void main() {
#ifdef FLAT
  // The triangle's plane, facing the camera by construction.
  vec3 n = normalize(cross(dFdx(surfaceIn.viewPosition), dFdy(surfaceIn.viewPosition)));
  vec3 colour = shade(n, surfaceIn.viewPosition, surfaceIn.albedo);
#else
  vec3 colour = gl_FrontFacing ? surfaceIn.frontColour : surfaceIn.backColour;
#endif
#ifdef WIREFRAME
  // Box-filtered coverage of a line wireframeWidth pixels wide centred on the nearest edge.
  vec3 edges = surfaceIn.edgeDistance;
  float distance = min(edges.x, min(edges.y, edges.z));
  float coverage = clamp(0.5 * wireframeWidth + 0.5 - distance, 0.0, 1.0);
  colour = mix(colour, wireframeColour, coverage);
#endif
  fragmentColour = vec4(colour, 1.0);
}
)glsl";

std::string glsl(const char* body, const char* defines = "", const char* functions = "") {
  return std::string("#version 330 core\n") + defines + functions + body;
}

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

namespace {

ShaderProgram meshProgram(bool flat, bool wireframe) {
  const std::string defines =
      std::string(flat ? "#define FLAT\n" : "") + (wireframe ? "#define WIREFRAME\n" : "");
  const std::string name = std::string(flat ? "flat" : "smooth") + (wireframe ? " wireframe" : "") + " mesh";
  return ShaderProgram(name, {glsl(meshVertexShader, defines.c_str(), lightingFunctions),
                              wireframe ? glsl(wireframeGeometryShader) : std::string(),
                              glsl(meshFragmentShader, defines.c_str(), lightingFunctions)});
}

}  // namespace

SceneRenderer::SceneRenderer()
    : meshPrograms_{meshProgram(false, false), meshProgram(true, false), meshProgram(false, true),
                    meshProgram(true, true)},
      backgroundProgram_("background", {backgroundVertexShader, "", backgroundFragmentShader}) {}

void SceneRenderer::drawBackground(const Background& background, const Viewport& viewport) const {
  // Always passing and writing the far depth makes the gradient double as the depth clear.
  drawGradient(background, viewport, GL_ALWAYS, true);
}

void SceneRenderer::drawBackgroundBehindScene(const Background& background, const Viewport& viewport) const {
  // At the far plane, LEQUAL passes only where nothing was drawn: covered pixels are never shaded twice.
  drawGradient(background, viewport, GL_LEQUAL, false);
}

void SceneRenderer::drawGradient(const Background& background, const Viewport& viewport, GLenum depthFunction,
                                 bool writeDepth) const {
  if (viewport.width <= 0 || viewport.height <= 0) return;
  GlStateGuard guard;
  setCommonState();
  useViewport(viewport);
  glDepthFunc(depthFunction);
  glDepthMask(writeDepth ? GL_TRUE : GL_FALSE);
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
  const glm::mat4 view = camera.viewMatrix();
  const glm::mat4 projection = camera.projectionMatrix(viewport.aspect());
  for (const SceneItem& item : scene.items) {
    if (item.mesh == nullptr) continue;
    const MeshStyle& style = item.style;
    const ShaderProgram& program = meshPrograms_[(style.flatShading ? 1 : 0) + (style.wireframe ? 2 : 0)];
    glUseProgram(program.id());
    const glm::mat4 modelView = view * item.model;
    program.set("projection", projection);
    program.set("modelView", modelView);
    program.set("normalMatrix", glm::inverseTranspose(glm::mat3(modelView)));
    program.set("materialColour", style.colour);
    program.set("useVertexColours", style.useVertexColours && item.mesh->hasVertexColours());
    program.set("specularStrength", style.specular);
    program.set("shininess", std::max(style.shininess, 1.0f));
    if (style.wireframe) {
      program.set("viewportSize", glm::vec2(viewport.width, viewport.height));
      program.set("wireframeColour", style.wireframeColour);
      program.set("wireframeWidth", style.wireframeWidth);
    }
    item.mesh->draw(style.coarse);
  }
}

}  // namespace n3dmm
