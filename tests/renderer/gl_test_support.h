#pragma once
// Shared pieces of the GL tests: one hidden context per suite, meshes with known shapes and pixel
// measurements against the background gradient.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include "model/geometry/mesh.h"
#include "renderer/image.h"
#include "renderer/offscreen_context.h"
#include "renderer/render_style.h"
#include "renderer/scene_renderer.h"

namespace n3dmm::testing {

// Suites derive from this; the context lives from the suite's first test to its last. Without a
// display the whole suite fails with the context's message (run under xvfb-run).
class GlTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    try {
      context() = std::make_unique<OffscreenContext>();
      renderer() = std::make_unique<SceneRenderer>();
    } catch (const std::exception& error) {
      contextError() = error.what();
    }
  }
  static void TearDownTestSuite() {
    renderer().reset();
    context().reset();
  }
  void SetUp() override {
    ASSERT_TRUE(context() != nullptr) << "no OpenGL context: " << contextError();
    context()->makeCurrent();
  }

  static std::unique_ptr<OffscreenContext>& context() {
    static std::unique_ptr<OffscreenContext> instance;
    return instance;
  }
  static std::unique_ptr<SceneRenderer>& renderer() {
    static std::unique_ptr<SceneRenderer> instance;
    return instance;
  }
  static std::string& contextError() {
    static std::string message;
    return message;
  }
};

// A UV sphere with one vertex per pole, triangles counter-clockwise seen from outside.
inline Mesh makeSphere(float radius, int rings, int segments) {
  Mesh mesh;
  const float pi = 3.14159265358979f;
  mesh.positions = {0.0f, radius, 0.0f};
  for (int ring = 1; ring < rings; ++ring) {
    const float polar = pi * static_cast<float>(ring) / static_cast<float>(rings);
    for (int segment = 0; segment < segments; ++segment) {
      const float azimuth = 2.0f * pi * static_cast<float>(segment) / static_cast<float>(segments);
      mesh.positions.insert(mesh.positions.end(),
                            {radius * std::sin(polar) * std::sin(azimuth), radius * std::cos(polar),
                             radius * std::sin(polar) * std::cos(azimuth)});
    }
  }
  mesh.positions.insert(mesh.positions.end(), {0.0f, -radius, 0.0f});
  const int south = 1 + (rings - 1) * segments;
  auto ringVertex = [&](int ring, int segment) { return 1 + (ring - 1) * segments + segment % segments; };
  for (int segment = 0; segment < segments; ++segment) {
    mesh.triangles.push_back({0, ringVertex(1, segment), ringVertex(1, segment + 1)});
    mesh.triangles.push_back({south, ringVertex(rings - 1, segment + 1), ringVertex(rings - 1, segment)});
  }
  for (int ring = 1; ring + 1 < rings; ++ring) {
    for (int segment = 0; segment < segments; ++segment) {
      const int a = ringVertex(ring, segment), b = ringVertex(ring, segment + 1);
      const int c = ringVertex(ring + 1, segment), d = ringVertex(ring + 1, segment + 1);
      mesh.triangles.push_back({a, c, d});
      mesh.triangles.push_back({a, d, b});
    }
  }
  return mesh;
}

// A square [-half, half]^2 in the z = 0 plane, split into cells, counter-clockwise seen from +z.
inline Mesh makeSquare(float half, int cells) {
  Mesh mesh;
  for (int row = 0; row <= cells; ++row) {
    for (int column = 0; column <= cells; ++column) {
      mesh.positions.insert(
          mesh.positions.end(),
          {-half + 2.0f * half * static_cast<float>(column) / static_cast<float>(cells),
           -half + 2.0f * half * static_cast<float>(row) / static_cast<float>(cells), 0.0f});
    }
  }
  for (int row = 0; row < cells; ++row) {
    for (int column = 0; column < cells; ++column) {
      const int a = row * (cells + 1) + column;
      const int b = a + 1, c = a + cells + 1, d = c + 1;
      mesh.triangles.push_back({a, b, d});
      mesh.triangles.push_back({a, d, c});
    }
  }
  return mesh;
}

// The gradient's colour at a pixel row (0 = top), as 0-255 values, sampled at the pixel centre.
inline glm::vec3 backgroundAt(const Background& background, int row, int height) {
  const float t = 1.0f - (static_cast<float>(row) + 0.5f) / static_cast<float>(height);
  return 255.0f * (background.bottom + t * (background.top - background.bottom));
}

inline int largestChannelDifference(const uint8_t* pixel, const glm::vec3& colour) {
  int largest = 0;
  for (int c = 0; c < 3; ++c) {
    largest =
        std::max(largest, static_cast<int>(std::lround(std::abs(static_cast<float>(pixel[c]) - colour[c]))));
  }
  return largest;
}

// Pixels that differ from the background row colour by more than a few levels: the mesh's footprint.
inline bool isMeshPixel(const Image& image, int x, int y, const Background& background = Background{}) {
  return largestChannelDifference(image.pixel(x, y), backgroundAt(background, y, image.height)) > 6;
}

inline double coverage(const Image& image, const Background& background = Background{}) {
  size_t covered = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) covered += isMeshPixel(image, x, y, background) ? 1 : 0;
  }
  return static_cast<double>(covered) / (static_cast<double>(image.width) * image.height);
}

// Mean x of the mesh's footprint, in pixels.
inline double footprintCentreX(const Image& image) {
  double sum = 0.0;
  size_t count = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (isMeshPixel(image, x, y)) {
        sum += x + 0.5;
        ++count;
      }
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : -1.0;
}

}  // namespace n3dmm::testing
