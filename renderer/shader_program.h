#pragma once
// A linked GLSL program built from source strings, with uniform setters. Compile and link errors become
// std::runtime_error carrying the program's name, the stage and the driver's log.
#include <epoxy/gl.h>

#include <glm/glm.hpp>
#include <string>
#include <string_view>
#include <unordered_map>

#include "renderer/gl_objects.h"

namespace n3dmm {

struct ShaderSources {
  std::string_view vertex;
  std::string_view geometry;  // empty for none
  std::string_view fragment;
};

class ShaderProgram {
 public:
  ShaderProgram(std::string name, const ShaderSources& sources);  // needs a current context

  GLuint id() const { return program_.id(); }
  const std::string& name() const { return name_; }

  // Setters act on the program bound with glUseProgram (GL 3.3 has no glProgramUniform). Uniforms the
  // linker optimised away are ignored, as GL itself does for location -1.
  void set(const char* uniform, int value) const;
  void set(const char* uniform, bool value) const { set(uniform, value ? 1 : 0); }
  void set(const char* uniform, float value) const;
  void set(const char* uniform, const glm::vec2& value) const;
  void set(const char* uniform, const glm::vec3& value) const;
  void set(const char* uniform, const glm::mat3& value) const;
  void set(const char* uniform, const glm::mat4& value) const;

 private:
  GLint location(const char* uniform) const;

  std::string name_;
  GlProgram program_;
  mutable std::unordered_map<std::string, GLint> locations_;
};

}  // namespace n3dmm
