#include "renderer/gpu_mesh.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "renderer/offscreen_target.h"
#include "tests/renderer/gl_test_support.h"

namespace n3dmm {
namespace {

using testing::coverage;
using testing::isMeshPixel;
using testing::makeSphere;
using testing::makeSquare;

class GpuMeshGLTest : public testing::GlTest {};

TEST_F(GpuMeshGLTest, UploadRecordsCountsAndBounds) {
  GpuMesh mesh;
  EXPECT_EQ(mesh.vertexCount(), 0u);
  EXPECT_EQ(mesh.triangleCount(), 0u);
  const Mesh sphere = makeSphere(2.0f, 8, 12);
  mesh.upload(sphere);
  EXPECT_EQ(mesh.vertexCount(), sphere.vertexCount());
  EXPECT_EQ(mesh.triangleCount(), sphere.triangleCount());
  EXPECT_FALSE(mesh.hasVertexColours());
  EXPECT_FLOAT_EQ(mesh.bounds().max[1], 2.0f);
  EXPECT_FLOAT_EQ(mesh.bounds().min[1], -2.0f);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_F(GpuMeshGLTest, ReuploadingADifferentMeshReplacesIt) {
  // A sphere, then a square of different size (buffers reallocated), then another square (in place).
  GpuMesh mesh;
  mesh.upload(makeSphere(1.0f, 16, 32));
  mesh.upload(makeSquare(0.4f, 3));
  EXPECT_EQ(mesh.vertexCount(), 16u);
  mesh.upload(makeSquare(0.8f, 3));
  Scene scene;
  scene.items.push_back({&mesh, MeshStyle{}, glm::mat4(1.0f)});
  OrbitCamera camera;
  camera.setDistance(6.0f);
  const Image image = renderOffscreen(*renderer(), scene, camera, 100, 100);
  // A 1.6-wide square at distance 6 covers (1.6 / (2 * 6 * tan 15 degrees))^2 = 24.7% of the view.
  EXPECT_NEAR(coverage(image), 0.247, 0.02);
  EXPECT_TRUE(isMeshPixel(image, 50, 50));
}

TEST_F(GpuMeshGLTest, CoarseTrianglesAreDrawnOverTheSameVerticesOnlyWhenAsked) {
  // A 4 x 4 square; its coarse surface is one triangle over three corners: the lower-left half.
  GpuMesh mesh;
  mesh.upload(makeSquare(0.8f, 4));
  const std::vector<Triangle> halfOfTheSquare{{0, 4, 20}};
  mesh.setCoarseTriangles(halfOfTheSquare);
  EXPECT_EQ(mesh.coarseTriangleCount(), 1u);
  OrbitCamera camera;
  camera.setDistance(6.0f);
  const auto render = [&](bool coarse) {
    MeshStyle style;
    style.coarse = coarse;
    Scene scene;
    scene.items.push_back({&mesh, style, glm::mat4(1.0f)});
    return renderOffscreen(*renderer(), scene, camera, 100, 100);
  };
  const Image full = render(false), coarse = render(true);
  EXPECT_NEAR(coverage(full), 0.247, 0.02);
  EXPECT_NEAR(coverage(coarse), 0.247 / 2, 0.02);
  EXPECT_TRUE(isMeshPixel(coarse, 30, 70));   // lower left: inside the coarse triangle
  EXPECT_FALSE(isMeshPixel(coarse, 70, 30));  // upper right: only the full surface covers it
  EXPECT_TRUE(isMeshPixel(full, 70, 30));

  // Positions move under both surfaces: the coarse one follows the vertices it shares.
  Mesh moved = makeSquare(0.8f, 4);
  for (size_t i = 0; i < moved.positions.size(); i += 3) moved.positions[i] -= 0.4f;
  mesh.updatePositions(moved.positions.data(), moved.vertexCount());
  EXPECT_FALSE(isMeshPixel(render(true), 70, 70));
  EXPECT_TRUE(isMeshPixel(render(true), 20, 70));

  // A bad index is refused and the coarse surface stays; a new upload drops it.
  EXPECT_THROW(mesh.setCoarseTriangles({{0, 4, 25}}), std::runtime_error);
  EXPECT_EQ(mesh.coarseTriangleCount(), 1u);
  mesh.upload(makeSquare(0.8f, 4));
  EXPECT_EQ(mesh.coarseTriangleCount(), 0u);
  EXPECT_NEAR(coverage(render(true)), 0.247, 0.02);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_F(GpuMeshGLTest, RejectsMismatchedCountsAndBadIndices) {
  GpuMesh mesh;
  const Mesh square = makeSquare(1.0f, 2);
  mesh.upload(square);
  try {
    mesh.updatePositions(square.positions.data(), square.vertexCount() - 1);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("expected 9 vertices"), std::string::npos) << error.what();
  }
  const std::vector<float> colours(3 * 20, 0.5f);
  EXPECT_THROW(mesh.setVertexColours(colours.data(), 20), std::runtime_error);

  Mesh broken = square;
  broken.triangles.push_back({0, 1, 9});
  EXPECT_THROW(mesh.upload(broken), std::runtime_error);
  // A refused upload, even of a smaller mesh, leaves the previous one intact and updatable.
  Mesh smallBroken;
  smallBroken.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  smallBroken.triangles = {{0, 1, 5}};
  EXPECT_THROW(mesh.upload(smallBroken), std::runtime_error);
  EXPECT_EQ(mesh.vertexCount(), 9u);
  EXPECT_EQ(mesh.triangleCount(), square.triangleCount());
  mesh.updatePositions(square.positions.data(), square.vertexCount());
  Scene scene;
  scene.items.push_back({&mesh, MeshStyle{}, glm::mat4(1.0f)});
  OrbitCamera camera;
  camera.setDistance(6.0f);
  EXPECT_TRUE(isMeshPixel(renderOffscreen(*renderer(), scene, camera, 64, 64), 32, 32));
}

TEST_F(GpuMeshGLTest, MovedMeshKeepsItsBuffers) {
  GpuMesh first;
  first.upload(makeSphere(1.0f, 16, 32));
  GpuMesh second = std::move(first);
  Scene scene;
  scene.items.push_back({&second, MeshStyle{}, glm::mat4(1.0f)});
  OrbitCamera camera;
  camera.setDistance(6.0f);
  EXPECT_TRUE(isMeshPixel(renderOffscreen(*renderer(), scene, camera, 64, 64), 32, 32));
}

}  // namespace
}  // namespace n3dmm
