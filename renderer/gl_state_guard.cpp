#include "renderer/gl_state_guard.h"

namespace n3dmm {
namespace {

void setEnabled(GLenum capability, bool enabled) {
  if (enabled) {
    glEnable(capability);
  } else {
    glDisable(capability);
  }
}

}  // namespace

GlStateGuard::GlStateGuard() {
  glGetIntegerv(GL_CURRENT_PROGRAM, &program_);
  glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &vertexArray_);
  glGetIntegerv(GL_ARRAY_BUFFER_BINDING, &arrayBuffer_);
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &drawFramebuffer_);
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &readFramebuffer_);
  glGetIntegerv(GL_RENDERBUFFER_BINDING, &renderbuffer_);
  glGetIntegerv(GL_ACTIVE_TEXTURE, &activeTexture_);
  glGetIntegerv(GL_TEXTURE_BINDING_2D, &texture2d_);
  glGetIntegerv(GL_VIEWPORT, viewport_.data());
  glGetFloatv(GL_COLOR_CLEAR_VALUE, clearColour_.data());
  glGetDoublev(GL_DEPTH_CLEAR_VALUE, &clearDepth_);
  glGetIntegerv(GL_DEPTH_FUNC, &depthFunc_);
  glGetBooleanv(GL_DEPTH_WRITEMASK, &depthMask_);
  glGetIntegerv(GL_PACK_ALIGNMENT, &packAlignment_);
  glGetIntegerv(GL_UNPACK_ALIGNMENT, &unpackAlignment_);
  depthTest_ = glIsEnabled(GL_DEPTH_TEST);
  cullFace_ = glIsEnabled(GL_CULL_FACE);
  blend_ = glIsEnabled(GL_BLEND);
  scissorTest_ = glIsEnabled(GL_SCISSOR_TEST);
  multisample_ = glIsEnabled(GL_MULTISAMPLE);
  framebufferSrgb_ = glIsEnabled(GL_FRAMEBUFFER_SRGB);
}

GlStateGuard::~GlStateGuard() {
  glUseProgram(static_cast<GLuint>(program_));
  glBindVertexArray(static_cast<GLuint>(vertexArray_));
  glBindBuffer(GL_ARRAY_BUFFER, static_cast<GLuint>(arrayBuffer_));
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(drawFramebuffer_));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(readFramebuffer_));
  glBindRenderbuffer(GL_RENDERBUFFER, static_cast<GLuint>(renderbuffer_));
  glActiveTexture(static_cast<GLenum>(activeTexture_));
  glBindTexture(GL_TEXTURE_2D, static_cast<GLuint>(texture2d_));
  glViewport(viewport_[0], viewport_[1], viewport_[2], viewport_[3]);
  glClearColor(clearColour_[0], clearColour_[1], clearColour_[2], clearColour_[3]);
  glClearDepth(clearDepth_);
  glDepthFunc(static_cast<GLenum>(depthFunc_));
  glDepthMask(depthMask_);
  glPixelStorei(GL_PACK_ALIGNMENT, packAlignment_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, unpackAlignment_);
  setEnabled(GL_DEPTH_TEST, depthTest_);
  setEnabled(GL_CULL_FACE, cullFace_);
  setEnabled(GL_BLEND, blend_);
  setEnabled(GL_SCISSOR_TEST, scissorTest_);
  setEnabled(GL_MULTISAMPLE, multisample_);
  setEnabled(GL_FRAMEBUFFER_SRGB, framebufferSrgb_);
}

}  // namespace n3dmm
