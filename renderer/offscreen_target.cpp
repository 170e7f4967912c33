#include "renderer/offscreen_target.h"

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "renderer/gl_state_guard.h"

namespace n3dmm {
namespace {

std::string framebufferStatusName(GLenum status) {
  switch (status) {
    case GL_FRAMEBUFFER_UNDEFINED:
      return "GL_FRAMEBUFFER_UNDEFINED";
    case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT:
      return "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT:
      return "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT";
    case GL_FRAMEBUFFER_UNSUPPORTED:
      return "GL_FRAMEBUFFER_UNSUPPORTED";
    case GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE:
      return "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE";
    default:
      return "status " + std::to_string(status);
  }
}

void checkComplete(GLenum target, const char* which, int width, int height) {
  const GLenum status = glCheckFramebufferStatus(target);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("offscreen target " + std::to_string(width) + " x " + std::to_string(height) +
                             ": " + which + " framebuffer incomplete (" + framebufferStatusName(status) +
                             ")");
  }
}

}  // namespace

OffscreenTarget::OffscreenTarget(int width, int height, int samples) : width_(width), height_(height) {
  GLint maxRenderbuffer = 0;
  GLint maxTexture = 0;
  GLint maxViewport[2] = {0, 0};
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxRenderbuffer);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxTexture);
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, maxViewport);
  const int maxSideHere = std::min({maxSide(), maxRenderbuffer, maxTexture, maxViewport[0], maxViewport[1]});
  if (width < 1 || height < 1 || width > maxSideHere || height > maxSideHere ||
      static_cast<long long>(width) * height > maxPixels()) {
    throw std::runtime_error("offscreen target: expected 1 to " + std::to_string(maxSideHere) +
                             " pixels per side and at most " + std::to_string(maxPixels()) +
                             " in total, got " + std::to_string(width) + " x " + std::to_string(height));
  }
  GLint maxSamples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
  samples_ = std::clamp(samples, 0, static_cast<int>(maxSamples));

  GlStateGuard guard;
  // Earlier errors are not ours to report; a bounded loop because a lost context may repeat one forever.
  for (int i = 0; i < 32 && glGetError() != GL_NO_ERROR; ++i) {
  }
  glBindRenderbuffer(GL_RENDERBUFFER, multisampledColour_.id());
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, multisampledDepth_.id());
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_DEPTH_COMPONENT24, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, multisampledFramebuffer_.id());
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, multisampledColour_.id());
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, multisampledDepth_.id());
  checkComplete(GL_FRAMEBUFFER, "multisampled", width, height);

  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, resolvedColour_.id());
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindFramebuffer(GL_FRAMEBUFFER, resolvedFramebuffer_.id());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, resolvedColour_.id(), 0);
  checkComplete(GL_FRAMEBUFFER, "resolve", width, height);
  if (glGetError() == GL_OUT_OF_MEMORY) {
    throw std::runtime_error("offscreen target " + std::to_string(width) + " x " + std::to_string(height) +
                             ": the driver is out of memory");
  }
}

Image OffscreenTarget::render(const std::function<void()>& draw) {
  GlStateGuard guard;
  glBindFramebuffer(GL_FRAMEBUFFER, multisampledFramebuffer_.id());
  glViewport(0, 0, width_, height_);
  glDisable(GL_SCISSOR_TEST);  // a scissor box left by the caller would clip the clear
  glDepthMask(GL_TRUE);
  glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  draw();

  glBindFramebuffer(GL_READ_FRAMEBUFFER, multisampledFramebuffer_.id());
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolvedFramebuffer_.id());
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);

  Image image;
  image.width = width_;
  image.height = height_;
  const size_t rowBytes = 4 * static_cast<size_t>(width_);
  image.pixels.resize(rowBytes * static_cast<size_t>(height_));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, resolvedFramebuffer_.id());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, image.pixels.data());
  // GL rows start at the bottom; images start at the top.
  for (size_t top = 0, bottom = static_cast<size_t>(height_) - 1; top < bottom; ++top, --bottom) {
    std::swap_ranges(image.pixels.begin() + static_cast<std::ptrdiff_t>(top * rowBytes),
                     image.pixels.begin() + static_cast<std::ptrdiff_t>((top + 1) * rowBytes),
                     image.pixels.begin() + static_cast<std::ptrdiff_t>(bottom * rowBytes));
  }
  return image;
}

Image renderOffscreen(const SceneRenderer& renderer, const Scene& scene, const OrbitCamera& camera, int width,
                      int height, const Background& background) {
  OffscreenTarget target(width, height);
  return target.render([&] {
    const Viewport full{0, 0, width, height};
    renderer.drawBackground(background, full);
    renderer.drawScene(scene, camera, full);
  });
}

}  // namespace n3dmm
