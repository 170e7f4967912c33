#pragma once
// Saves the OpenGL state the renderer touches and puts it back on scope exit, so drawing a mesh or an
// offscreen picture never disturbs the caller (the explorer's ImGui pass, another renderer).
#include <epoxy/gl.h>

#include <array>

namespace n3dmm {

class GlStateGuard {
 public:
  GlStateGuard();   // reads the state; needs a current context
  ~GlStateGuard();  // restores it

  GlStateGuard(const GlStateGuard&) = delete;
  GlStateGuard& operator=(const GlStateGuard&) = delete;

 private:
  GLint program_ = 0;
  GLint vertexArray_ = 0;
  GLint arrayBuffer_ = 0;
  GLint drawFramebuffer_ = 0;
  GLint readFramebuffer_ = 0;
  GLint renderbuffer_ = 0;
  GLint activeTexture_ = 0;
  GLint texture2d_ = 0;
  std::array<GLint, 4> viewport_{};
  std::array<GLfloat, 4> clearColour_{};
  GLdouble clearDepth_ = 1.0;
  GLint depthFunc_ = GL_LESS;
  GLboolean depthMask_ = GL_TRUE;
  GLint packAlignment_ = 4;
  GLint unpackAlignment_ = 4;
  bool depthTest_ = false;
  bool cullFace_ = false;
  bool blend_ = false;
  bool scissorTest_ = false;
  bool multisample_ = true;
  bool framebufferSrgb_ = false;
};

}  // namespace n3dmm
