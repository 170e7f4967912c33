#include "renderer/offscreen_context.h"

#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace n3dmm {
namespace {

TEST(OffscreenContextGLTest, CreatesAHiddenCoreProfileContext) {
  OffscreenContext context;
  EXPECT_GE(epoxy_gl_version(), 33);
  GLint profile = 0;
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT);
  GLint flags = 0;
  glGetIntegerv(GL_CONTEXT_FLAGS, &flags);
  EXPECT_TRUE(flags & GL_CONTEXT_FLAG_FORWARD_COMPATIBLE_BIT);
  EXPECT_FALSE(context.description().empty());
  // A second context at the same time works and does not tear GLFW down for the first.
  {
    OffscreenContext second;
    EXPECT_GE(epoxy_gl_version(), 33);
  }
  context.makeCurrent();
  EXPECT_GE(epoxy_gl_version(), 33);
}

// Runs in a fresh process (threadsafe death test: re-executed binary) so that GLFW was never initialised
// with a display there.
[[noreturn]] void createContextWithoutDisplay() {
  ::unsetenv("DISPLAY");
  ::unsetenv("WAYLAND_DISPLAY");
  try {
    OffscreenContext context;
  } catch (const std::runtime_error& error) {
    std::fprintf(stderr, "%s\n", error.what());
    std::exit(3);
  }
  std::exit(0);
}

// Mesa can be told to offer an older OpenGL than it has, which is how a machine without 3.3 looks.
[[noreturn]] void createContextWithOldMesa() {
  ::setenv("MESA_GL_VERSION_OVERRIDE", "3.1", 1);
  try {
    OffscreenContext context;
  } catch (const std::runtime_error& error) {
    std::fprintf(stderr, "%s\n", error.what());
    std::exit(3);
  }
  std::exit(0);
}

class OffscreenContextDeathGLTest : public ::testing::Test {
 protected:
  void SetUp() override {
    previousStyle_ = GTEST_FLAG_GET(death_test_style);
    GTEST_FLAG_SET(death_test_style, "threadsafe");
  }
  void TearDown() override { GTEST_FLAG_SET(death_test_style, previousStyle_); }

 private:
  std::string previousStyle_;
};

TEST_F(OffscreenContextDeathGLTest, NoDisplayGivesAClearError) {
  EXPECT_EXIT(createContextWithoutDisplay(), ::testing::ExitedWithCode(3), "no display.*xvfb-run");
}

// GL tests run under Xvfb, whose GLX is always Mesa's, so the override is honoured.
TEST_F(OffscreenContextDeathGLTest, MissingOpenGl33GivesAClearError) {
  EXPECT_EXIT(createContextWithOldMesa(), ::testing::ExitedWithCode(3), "OpenGL 3.3");
}

}  // namespace
}  // namespace n3dmm
