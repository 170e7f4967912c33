#include "renderer/gl_objects.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <utility>

#include "renderer/gl_state_guard.h"
#include "renderer/shader_program.h"
#include "tests/renderer/gl_test_support.h"

namespace n3dmm {
namespace {

class GlObjectsGLTest : public testing::GlTest {};

TEST_F(GlObjectsGLTest, OwnerDeletesItsNameAndMovesTransferIt) {
  GLuint name = 0;
  {
    GlBuffer buffer;
    name = buffer.id();
    ASSERT_NE(name, 0u);
    // A generated name becomes a buffer object only once bound.
    GlStateGuard guard;
    glBindBuffer(GL_ARRAY_BUFFER, name);
    EXPECT_TRUE(glIsBuffer(name));

    GlBuffer moved = std::move(buffer);
    EXPECT_EQ(moved.id(), name);
    EXPECT_EQ(buffer.id(), 0u);  // NOLINT(bugprone-use-after-move): the moved-from state is the point
    EXPECT_FALSE(buffer);
    GlBuffer assigned(noCreate);
    EXPECT_FALSE(assigned);
    assigned = std::move(moved);
    EXPECT_EQ(assigned.id(), name);
    EXPECT_TRUE(glIsBuffer(name));
  }
  EXPECT_FALSE(glIsBuffer(name));
}

TEST_F(GlObjectsGLTest, MoveAssignmentDeletesTheOverwrittenObject) {
  GlTexture kept;
  GlTexture overwritten;
  const GLuint overwrittenName = overwritten.id();
  {
    GlStateGuard guard;
    glBindTexture(GL_TEXTURE_2D, overwrittenName);
  }
  EXPECT_TRUE(glIsTexture(overwrittenName));
  overwritten = std::move(kept);
  EXPECT_FALSE(glIsTexture(overwrittenName));
}

TEST_F(GlObjectsGLTest, ShaderErrorsNameTheProgramAndStage) {
  const char* vertex = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n";
  const char* brokenFragment =
      "#version 330 core\nout vec4 colour;\nvoid main() { colour = undefinedThing; }\n";
  try {
    ShaderProgram program("test-program", {vertex, "", brokenFragment});
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("test-program"), std::string::npos) << message;
    EXPECT_NE(message.find("fragment shader failed to compile"), std::string::npos) << message;
  }
  const char* fragment = "#version 330 core\nout vec4 colour;\nvoid main() { colour = vec4(1.0); }\n";
  ShaderProgram working("working", {vertex, "", fragment});
  EXPECT_TRUE(glIsProgram(working.id()));
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

}  // namespace
}  // namespace n3dmm
