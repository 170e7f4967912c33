#include "renderer/gpu_mesh.h"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "model/geometry/vertex_normals.h"
#include "renderer/gl_state_guard.h"

namespace n3dmm {
namespace {

static_assert(sizeof(Triangle) == 3 * sizeof(GLuint), "triangles are uploaded as packed 32-bit indices");

enum AttributeLocation : GLuint { positionLocation = 0, normalLocation = 1, colourLocation = 2 };

GLsizeiptr byteSize(size_t floatCount) {
  return static_cast<GLsizeiptr>(floatCount * sizeof(float));
}

// Buffers are overwritten in place when the size is unchanged: glBufferData would orphan and reallocate.
void writeBuffer(GLenum target, GLuint buffer, GLsizeiptr bytes, const void* data, bool reallocate) {
  glBindBuffer(target, buffer);
  if (reallocate) {
    glBufferData(target, bytes, data, target == GL_ELEMENT_ARRAY_BUFFER ? GL_STATIC_DRAW : GL_DYNAMIC_DRAW);
  } else {
    glBufferSubData(target, 0, bytes, data);
  }
}

void attachAttribute(GLuint location, GLuint buffer) {
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glVertexAttribPointer(location, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  glEnableVertexAttribArray(location);
}

}  // namespace

GpuMesh::GpuMesh() {
  GlStateGuard guard;
  glBindVertexArray(vertexArray_.id());
  attachAttribute(positionLocation, positionBuffer_.id());
  attachAttribute(normalLocation, normalBuffer_.id());
  // Colours stay disabled until set: the shader is told not to read them.
  glBindBuffer(GL_ARRAY_BUFFER, colourBuffer_.id());
  glVertexAttribPointer(colourLocation, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
}

void GpuMesh::upload(const Mesh& mesh) {
  const size_t vertexCount = mesh.vertexCount();
  // Normals first: computing them validates every index before anything reaches the GPU, and into a
  // fresh array so that a refused mesh leaves the previous one fully usable.
  std::vector<float> normals(vertexCount * 3);
  computeVertexNormals(mesh.positions.data(), vertexCount, mesh.triangles, normals.data());
  normals_ = std::move(normals);

  GlStateGuard guard;
  glBindVertexArray(vertexArray_.id());
  const bool sameTriangleCount = mesh.triangles.size() == triangles_.size() && !triangles_.empty();
  triangles_ = mesh.triangles;
  // The element buffer binding is vertex array state, hence bound while our vertex array is.
  writeBuffer(GL_ELEMENT_ARRAY_BUFFER, indexBuffer_.id(),
              static_cast<GLsizeiptr>(triangles_.size() * sizeof(Triangle)), triangles_.data(),
              !sameTriangleCount);
  const bool reallocate = vertexCount != vertexCount_ || vertexCount == 0;
  vertexCount_ = vertexCount;
  writePositions(mesh.positions.data(), reallocate);
  hasColours_ = false;
  glDisableVertexAttribArray(colourLocation);
  coarseTriangleCount_ = 0;
}

void GpuMesh::setCoarseTriangles(const std::vector<Triangle>& triangles) {
  for (const Triangle& triangle : triangles) {
    for (int32_t vertex : triangle) {
      if (vertex < 0 || static_cast<size_t>(vertex) >= vertexCount_) {
        throw std::runtime_error("GpuMesh::setCoarseTriangles: vertex " + std::to_string(vertex) +
                                 " of a mesh of " + std::to_string(vertexCount_) + " vertices");
      }
    }
  }
  // Filled through the array target: the element target is vertex array state, and the coarse buffer is bound
  // to our vertex array only while drawing it.
  GlStateGuard guard;
  glBindBuffer(GL_ARRAY_BUFFER, coarseIndexBuffer_.id());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(triangles.size() * sizeof(Triangle)), triangles.data(),
               GL_STATIC_DRAW);
  coarseTriangleCount_ = triangles.size();
}

void GpuMesh::updatePositions(const float* positions, size_t vertexCount) {
  if (vertexCount != vertexCount_) {
    throw std::runtime_error("GpuMesh::updatePositions: expected " + std::to_string(vertexCount_) +
                             " vertices (the uploaded topology), got " + std::to_string(vertexCount));
  }
  computeVertexNormals(positions, vertexCount, triangles_, normals_.data());
  GlStateGuard guard;
  writePositions(positions, false);
}

void GpuMesh::writePositions(const float* positions, bool reallocate) {
  bounds_ = boundingBox(positions, vertexCount_);
  writeBuffer(GL_ARRAY_BUFFER, positionBuffer_.id(), byteSize(vertexCount_ * 3), positions, reallocate);
  writeBuffer(GL_ARRAY_BUFFER, normalBuffer_.id(), byteSize(vertexCount_ * 3), normals_.data(), reallocate);
}

void GpuMesh::setVertexColours(const float* rgb, size_t vertexCount) {
  if (vertexCount != vertexCount_) {
    throw std::runtime_error("GpuMesh::setVertexColours: expected " + std::to_string(vertexCount_) +
                             " colours (one per vertex), got " + std::to_string(vertexCount));
  }
  GlStateGuard guard;
  glBindVertexArray(vertexArray_.id());
  writeBuffer(GL_ARRAY_BUFFER, colourBuffer_.id(), byteSize(vertexCount * 3), rgb,
              colourCapacity_ != vertexCount);
  colourCapacity_ = vertexCount;
  glEnableVertexAttribArray(colourLocation);
  hasColours_ = true;
}

void GpuMesh::clearVertexColours() {
  GlStateGuard guard;
  glBindVertexArray(vertexArray_.id());
  glDisableVertexAttribArray(colourLocation);
  hasColours_ = false;
}

void GpuMesh::draw(bool coarse) const {
  if (triangles_.empty()) return;
  glBindVertexArray(vertexArray_.id());
  const size_t count = drawnTriangleCount(coarse);
  if (!drawsCoarse(coarse)) {
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * count), GL_UNSIGNED_INT, nullptr);
    return;
  }
  // The element buffer binding is vertex array state: swap in the coarse one and back.
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, coarseIndexBuffer_.id());
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * count), GL_UNSIGNED_INT, nullptr);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, indexBuffer_.id());
}

}  // namespace n3dmm
