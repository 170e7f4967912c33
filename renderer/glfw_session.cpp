#include "renderer/glfw_session.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>

namespace n3dmm {
namespace {

std::mutex errorMutex;
std::string lastError;

void recordGlfwError(int code, const char* description) {
  std::lock_guard<std::mutex> lock(errorMutex);
  lastError = std::string(description) + " (GLFW error " + std::to_string(code) + ")";
}

bool hasDisplayVariable() {
  const char* x11 = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  return (x11 != nullptr && *x11 != '\0') || (wayland != nullptr && *wayland != '\0');
}

}  // namespace

void initialiseGlfw() {
  static std::mutex initMutex;
  static bool initialised = false;
  std::lock_guard<std::mutex> lock(initMutex);
  if (initialised) return;
  glfwSetErrorCallback(recordGlfwError);
  if (glfwInit() != GLFW_TRUE) {
    const std::string reason = takeGlfwError();
    if (!hasDisplayVariable()) {
      throw std::runtime_error(
          "cannot create an OpenGL context: no display (DISPLAY is not set; run under "
          "xvfb-run for offscreen rendering): " +
          reason);
    }
    throw std::runtime_error("cannot create an OpenGL context: GLFW initialisation failed: " + reason);
  }
  initialised = true;
  std::atexit(glfwTerminate);
}

std::string takeGlfwError() {
  std::lock_guard<std::mutex> lock(errorMutex);
  std::string message = lastError.empty() ? std::string("no details from GLFW") : lastError;
  lastError.clear();
  return message;
}

}  // namespace n3dmm
