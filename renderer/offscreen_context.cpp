#include "renderer/offscreen_context.h"

#include <epoxy/gl.h>
// After epoxy, which must provide the GL declarations; GLFW is told to include none of its own.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <stdexcept>
#include <string>

#include "renderer/glfw_session.h"

namespace n3dmm {

OffscreenContext::OffscreenContext() {
  initialiseGlfw();
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  window_ = glfwCreateWindow(16, 16, "n3dmm offscreen", nullptr, nullptr);
  if (window_ == nullptr) {
    const std::string reason = takeGlfwError();
    throw std::runtime_error(
        "cannot create an OpenGL 3.3 core profile context (expected OpenGL 3.3 or newer "
        "with the core profile): " +
        reason);
  }
  glfwMakeContextCurrent(window_);
  // GLFW may hand out a context newer than asked for, never an older one; check anyway, because a
  // context without the core features would fail much later with obscure shader errors.
  if (epoxy_gl_version() < 33 || epoxy_is_desktop_gl() == 0) {
    const int found = epoxy_gl_version();
    glfwDestroyWindow(window_);
    throw std::runtime_error(
        "cannot create an OpenGL 3.3 core profile context: expected desktop OpenGL 3.3, got " +
        std::to_string(found / 10) + "." + std::to_string(found % 10));
  }
}

OffscreenContext::~OffscreenContext() {
  if (glfwGetCurrentContext() == window_) glfwMakeContextCurrent(nullptr);
  glfwDestroyWindow(window_);
}

void OffscreenContext::makeCurrent() {
  glfwMakeContextCurrent(window_);
}

std::string OffscreenContext::description() {
  makeCurrent();
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(renderer != nullptr ? renderer : "unknown renderer") + ", " +
         (version != nullptr ? version : "unknown version");
}

}  // namespace n3dmm
