#pragma once
// An OpenGL 3.3 core context without a visible window, for offscreen pictures and GL tests: a hidden
// GLFW window whose default framebuffer is never drawn to (all drawing goes to framebuffer objects).
#include <string>

struct GLFWwindow;

namespace n3dmm {

class OffscreenContext {
 public:
  // Creates the context and makes it current on this thread. Throws std::runtime_error saying why when
  // there is no display (for example DISPLAY unset: run under xvfb-run) or no OpenGL 3.3 core profile.
  OffscreenContext();
  ~OffscreenContext();

  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  void makeCurrent();

  // Makes the context current and returns GL_RENDERER and GL_VERSION, e.g.
  // "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa 22.3.6".
  std::string description();

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace n3dmm
