#pragma once
// The explorer's on-screen window: GLFW, an OpenGL 3.3 core context, vsync, resizable, HiDPI-aware, with
// Dear ImGui's GLFW and OpenGL3 backends attached. Files dropped on it are queued for the app.
#include <string>
#include <vector>

#include <glm/glm.hpp>

struct GLFWwindow;

namespace n3dmm {

class AppWindow {
 public:
  // Creates the window (hidden when visible is false: scripted runs and tests) and the ImGui context.
  // samples: multisampling of the window's framebuffer; -1 picks 4, or none on a software rasteriser.
  // Throws std::runtime_error saying why when there is no display or no OpenGL 3.3 core profile.
  AppWindow(int width, int height, const std::string& title, bool visible, int samples = -1);
  ~AppWindow();
  AppWindow(const AppWindow&) = delete;
  AppWindow& operator=(const AppWindow&) = delete;

  bool shouldClose() const;
  void requestClose();
  // Withdraws a close request (the user's or requestClose()'s), e.g. to ask a question first.
  void cancelClose();
  // Polls events and starts the ImGui frame (backends, then ImGui::NewFrame()).
  void beginFrame();
  // Sleeps until an event arrives or the timeout passes (the next beginFrame() handles the events); true
  // when it woke early, i.e. something happened.
  bool waitEvents(double timeoutSeconds);
  // Renders ImGui's draw data into the bound framebuffer (the window's or an offscreen target of the
  // framebuffer's size).
  void renderImGui() const;
  void swapBuffers();
  void makeCurrent();
  void setVsync(bool on);

  glm::ivec2 framebufferSize() const;  // pixels
  glm::ivec2 windowSize() const;       // screen coordinates (ImGui's units)
  float contentScale() const;          // the monitor's DPI scale, 1 on a plain display
  // Text and widget sizes: the font rasterised at 13 px times scale and ImGui's style scaled to match.
  // Call between frames (it rebuilds the font texture). Starts at contentScale().
  void setUiScale(float scale);
  float uiScale() const { return uiScale_; }
  // True once after the window moved to a monitor of another DPI scale (or the scale changed).
  bool takeContentScaleChange();
  std::vector<std::string> takeDroppedFiles();
  GLFWwindow* handle() const { return window_; }
  bool softwareRenderer() const { return software_; }

 private:
  GLFWwindow* window_ = nullptr;
  std::vector<std::string> dropped_;
  bool software_ = false;
  float uiScale_ = 0.0f;
  bool contentScaleChanged_ = false;
};

}  // namespace n3dmm
