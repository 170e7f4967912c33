#pragma once
// Plain appearance settings: the explorer's panels edit these and the renderer reads them at draw time.
// Colours are sRGB in [0, 1]; lighting happens in linear space.
#include <glm/glm.hpp>

namespace n3dmm {

struct MeshStyle {
  glm::vec3 colour{0.87f, 0.71f, 0.62f};  // soft skin tone
  bool flatShading = false;               // per-triangle normals instead of smooth vertex normals
  bool useVertexColours = false;          // the GpuMesh's colours (heatmaps) instead of colour
  bool wireframe = false;                 // triangle edges drawn over the shaded surface
  glm::vec3 wireframeColour{0.18f, 0.18f, 0.22f};
  float wireframeWidth = 1.0f;  // pixels
  float specular = 0.25f;       // strength of the highlights
  float shininess = 28.0f;      // Blinn-Phong exponent
  bool coarse = false;          // the mesh's coarse surface when it has one (the explorer while dragging)
};

// A vertical gradient behind the meshes.
struct Background {
  glm::vec3 top{0.90f, 0.92f, 0.95f};
  glm::vec3 bottom{0.58f, 0.62f, 0.69f};
};

}  // namespace n3dmm
