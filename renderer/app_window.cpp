#include "renderer/app_window.h"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <stdexcept>
#include <utility>

#include "renderer/glfw_session.h"

namespace n3dmm {

namespace {

GLFWwindow* createWindow(int width, int height, const std::string& title, bool visible, int samples) {
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, samples);
  glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_TRUE);
  GLFWwindow* window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (window == nullptr) {
    throw std::runtime_error("cannot open the explorer window (expected OpenGL 3.3 core): " + takeGlfwError());
  }
  glfwMakeContextCurrent(window);
  if (epoxy_gl_version() < 33) {
    glfwDestroyWindow(window);
    throw std::runtime_error("the explorer needs OpenGL 3.3; the driver offers " +
                             std::to_string(epoxy_gl_version() / 10) + "." + std::to_string(epoxy_gl_version() % 10));
  }
  return window;
}

// Software rasterisers (Mesa's llvmpipe and softpipe, SwiftShader) shade every sample on the CPU: 4x
// multisampling triples their frame time.
bool isSoftwareRenderer() {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const std::string name = renderer ? renderer : "";
  return name.find("llvmpipe") != std::string::npos || name.find("softpipe") != std::string::npos ||
         name.find("SwiftShader") != std::string::npos;
}

}  // namespace

AppWindow::AppWindow(int width, int height, const std::string& title, bool visible, int samples) {
  initialiseGlfw();
  window_ = createWindow(width, height, title, visible, samples >= 0 ? samples : 4);
  if (samples < 0 && isSoftwareRenderer()) {
    glfwDestroyWindow(window_);
    window_ = createWindow(width, height, title, visible, 0);
  }
  software_ = isSoftwareRenderer();
  glfwSwapInterval(1);
  glfwSetWindowUserPointer(window_, this);
  glfwSetDropCallback(window_, [](GLFWwindow* window, int count, const char** paths) {
    auto* self = static_cast<AppWindow*>(glfwGetWindowUserPointer(window));
    for (int i = 0; i < count; ++i) self->dropped_.emplace_back(paths[i]);
  });

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the app decides where the layout lives
  glfwSetWindowContentScaleCallback(window_, [](GLFWwindow* window, float, float) {
    static_cast<AppWindow*>(glfwGetWindowUserPointer(window))->contentScaleChanged_ = true;
  });
  ImGui_ImplGlfw_InitForOpenGL(window_, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  setUiScale(contentScale());
}

void AppWindow::setUiScale(float scale) {
  if (!(scale > 0.0f) || scale == uiScale_) return;
  ImGuiIO& io = ImGui::GetIO();
  io.Fonts->Clear();
  ImFontConfig font;
  font.SizePixels = 13.0f * scale;
  io.Fonts->AddFontDefault(&font);
  makeCurrent();
  ImGui_ImplOpenGL3_DestroyFontsTexture();
  ImGui_ImplOpenGL3_CreateFontsTexture();
  // From the unscaled style each time, so that changing the scale twice does not compound.
  ImGuiStyle style;
  ImGui::StyleColorsLight(&style);
  style.ScaleAllSizes(scale);
  style.WindowRounding = 0.0f;
  ImGui::GetStyle() = style;
  uiScale_ = scale;
}

bool AppWindow::takeContentScaleChange() {
  return std::exchange(contentScaleChanged_, false);
}

AppWindow::~AppWindow() {
  makeCurrent();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  if (glfwGetCurrentContext() == window_) glfwMakeContextCurrent(nullptr);
  glfwDestroyWindow(window_);
}

bool AppWindow::shouldClose() const {
  return glfwWindowShouldClose(window_) != 0;
}

void AppWindow::requestClose() {
  glfwSetWindowShouldClose(window_, GLFW_TRUE);
}

void AppWindow::cancelClose() {
  glfwSetWindowShouldClose(window_, GLFW_FALSE);
}

void AppWindow::beginFrame() {
  glfwPollEvents();
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
}

bool AppWindow::waitEvents(double timeoutSeconds) {
  const double start = glfwGetTime();
  glfwWaitEventsTimeout(timeoutSeconds);
  return glfwGetTime() - start < 0.9 * timeoutSeconds;
}

void AppWindow::renderImGui() const {
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

void AppWindow::swapBuffers() {
  glfwSwapBuffers(window_);
}

void AppWindow::makeCurrent() {
  glfwMakeContextCurrent(window_);
}

void AppWindow::setVsync(bool on) {
  makeCurrent();
  glfwSwapInterval(on ? 1 : 0);
}

glm::ivec2 AppWindow::framebufferSize() const {
  glm::ivec2 size;
  glfwGetFramebufferSize(window_, &size.x, &size.y);
  return size;
}

glm::ivec2 AppWindow::windowSize() const {
  glm::ivec2 size;
  glfwGetWindowSize(window_, &size.x, &size.y);
  return size;
}

float AppWindow::contentScale() const {
  float x = 1.0f, y = 1.0f;
  glfwGetWindowContentScale(window_, &x, &y);
  return x > 0.0f ? x : 1.0f;
}

std::vector<std::string> AppWindow::takeDroppedFiles() {
  std::vector<std::string> files;
  files.swap(dropped_);
  return files;
}

}  // namespace n3dmm
