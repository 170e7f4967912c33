#pragma once
// A multisampled offscreen framebuffer (RGBA8 colour, 24-bit depth) resolved into an RGBA8 texture,
// plus the one-call render used by the command line and the tests.
#include <functional>

#include "renderer/gl_objects.h"
#include "renderer/image.h"
#include "renderer/orbit_camera.h"
#include "renderer/render_style.h"
#include "renderer/scene_renderer.h"

namespace n3dmm {

class OffscreenTarget {
 public:
  // Needs a current context. samples is clamped to what the driver supports (GL_MAX_SAMPLES). Throws
  // std::runtime_error for sizes outside [1, maxSide()] per side or above maxPixels() in total, and
  // when the driver cannot build the framebuffer.
  OffscreenTarget(int width, int height, int samples = 4);

  int width() const { return width_; }
  int height() const { return height_; }
  int samples() const { return samples_; }

  // Binds the multisampled framebuffer with a full-size viewport, clears colour and depth, calls draw,
  // resolves into colourTexture() and returns the pixels. All GL state is restored afterwards.
  Image render(const std::function<void()>& draw);

  const GlTexture& colourTexture() const { return resolvedColour_; }  // the last render, resolved

  // Limits that keep a typo in --width from asking the driver for gigabytes.
  static constexpr int maxSide() { return 8192; }
  static constexpr long long maxPixels() { return 8192LL * 4096LL; }

 private:
  int width_;
  int height_;
  int samples_ = 0;
  GlRenderbuffer multisampledColour_;
  GlRenderbuffer multisampledDepth_;
  GlFramebuffer multisampledFramebuffer_;
  GlTexture resolvedColour_;
  GlFramebuffer resolvedFramebuffer_;
};

// Renders the scene through the camera over the background into a width x height image.
Image renderOffscreen(const SceneRenderer& renderer, const Scene& scene, const OrbitCamera& camera, int width,
                      int height, const Background& background = Background{});

}  // namespace n3dmm
