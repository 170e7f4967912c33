#pragma once
// A triangle mesh on the GPU: positions, smooth normals and optional per-vertex colours in dynamic vertex
// buffers, triangles in an index buffer, and optionally a coarser surface over a subset of the same vertices
// in a second one. Built for the explorer, which decodes a new shape every frame: updatePositions()
// recomputes normals and overwrites the buffers in place (glBufferSubData).
#include <cstddef>
#include <vector>

#include "model/geometry/mesh.h"
#include "renderer/gl_objects.h"

namespace n3dmm {

class GpuMesh {
 public:
  GpuMesh();  // an empty mesh; needs a current context

  // Uploads positions and triangles and drops any vertex colours and coarse surface. Buffers are reused in
  // place when the vertex or triangle count is unchanged. Throws std::runtime_error for an out-of-range index.
  void upload(const Mesh& mesh);
  // A lighter surface over the uploaded vertices (a hierarchy level's triangles in the template's numbering),
  // drawn instead of the full one when asked; shaded with the full mesh's normals. Throws
  // std::runtime_error for an index of no uploaded vertex.
  void setCoarseTriangles(const std::vector<Triangle>& triangles);
  // Replaces the positions of the uploaded topology (vertexCount() * 3 floats) and its normals. Throws
  // std::runtime_error when vertexCount differs from the uploaded mesh's.
  void updatePositions(const float* positions, size_t vertexCount);
  // Per-vertex RGB in [0, 1] (vertexCount() * 3 floats, sRGB like every colour the renderer takes).
  void setVertexColours(const float* rgb, size_t vertexCount);
  void clearVertexColours();

  size_t vertexCount() const { return vertexCount_; }
  size_t triangleCount() const { return triangles_.size(); }
  size_t coarseTriangleCount() const { return coarseTriangleCount_; }
  // What draw(coarse) draws: the coarse triangles when asked and set, else the full ones.
  size_t drawnTriangleCount(bool coarse) const {
    return drawsCoarse(coarse) ? coarseTriangleCount_ : triangles_.size();
  }
  bool hasVertexColours() const { return hasColours_; }
  const BoundingBox& bounds() const { return bounds_; }  // of the current positions

  // Draws the triangles (the coarse ones when asked and set) with the currently bound program; leaves its own
  // vertex array bound, so callers go through SceneRenderer, which restores the caller's state.
  void draw(bool coarse = false) const;

 private:
  void writePositions(const float* positions, bool reallocate);
  bool drawsCoarse(bool coarse) const { return coarse && coarseTriangleCount_ > 0; }

  GlVertexArray vertexArray_;
  GlBuffer positionBuffer_;
  GlBuffer normalBuffer_;
  GlBuffer colourBuffer_;
  GlBuffer indexBuffer_;
  GlBuffer coarseIndexBuffer_;
  std::vector<Triangle> triangles_;
  size_t coarseTriangleCount_ = 0;
  std::vector<float> normals_;  // scratch reused by every update
  size_t vertexCount_ = 0;
  size_t colourCapacity_ = 0;  // vertices the colour buffer was allocated for
  bool hasColours_ = false;
  BoundingBox bounds_;
};

}  // namespace n3dmm
