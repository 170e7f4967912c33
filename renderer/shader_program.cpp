#include "renderer/shader_program.h"

#include <algorithm>
#include <glm/gtc/type_ptr.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace n3dmm {
namespace {

// Shader objects are only needed until the program is linked, so they get a local owner.
class ShaderObject {
 public:
  explicit ShaderObject(GLenum stage) : id_(glCreateShader(stage)) {}
  ~ShaderObject() { glDeleteShader(id_); }
  ShaderObject(const ShaderObject&) = delete;
  ShaderObject& operator=(const ShaderObject&) = delete;
  GLuint id() const { return id_; }

 private:
  GLuint id_;
};

const char* stageName(GLenum stage) {
  switch (stage) {
    case GL_VERTEX_SHADER:
      return "vertex";
    case GL_GEOMETRY_SHADER:
      return "geometry";
    default:
      return "fragment";
  }
}

std::string shaderLog(GLuint shader) {
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::vector<char> log(static_cast<size_t>(std::max(length, 1)), '\0');
  glGetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), nullptr, log.data());
  return log.data();
}

std::string programLog(GLuint program) {
  GLint length = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::vector<char> log(static_cast<size_t>(std::max(length, 1)), '\0');
  glGetProgramInfoLog(program, static_cast<GLsizei>(log.size()), nullptr, log.data());
  return log.data();
}

void compile(const ShaderObject& shader, GLenum stage, std::string_view source, const std::string& name) {
  const char* text = source.data();
  const GLint length = static_cast<GLint>(source.size());
  glShaderSource(shader.id(), 1, &text, &length);
  glCompileShader(shader.id());
  GLint status = GL_FALSE;
  glGetShaderiv(shader.id(), GL_COMPILE_STATUS, &status);
  if (status != GL_TRUE) {
    throw std::runtime_error("shader program '" + name + "': " + stageName(stage) +
                             " shader failed to compile: " + shaderLog(shader.id()));
  }
}

}  // namespace

ShaderProgram::ShaderProgram(std::string name, const ShaderSources& sources) : name_(std::move(name)) {
  ShaderObject vertex(GL_VERTEX_SHADER);
  ShaderObject fragment(GL_FRAGMENT_SHADER);
  compile(vertex, GL_VERTEX_SHADER, sources.vertex, name_);
  compile(fragment, GL_FRAGMENT_SHADER, sources.fragment, name_);
  glAttachShader(program_.id(), vertex.id());
  glAttachShader(program_.id(), fragment.id());
  if (!sources.geometry.empty()) {
    ShaderObject geometry(GL_GEOMETRY_SHADER);
    compile(geometry, GL_GEOMETRY_SHADER, sources.geometry, name_);
    glAttachShader(program_.id(), geometry.id());
    glLinkProgram(program_.id());
    glDetachShader(program_.id(), geometry.id());
  } else {
    glLinkProgram(program_.id());
  }
  glDetachShader(program_.id(), vertex.id());
  glDetachShader(program_.id(), fragment.id());
  GLint status = GL_FALSE;
  glGetProgramiv(program_.id(), GL_LINK_STATUS, &status);
  if (status != GL_TRUE) {
    throw std::runtime_error("shader program '" + name_ + "': link failed: " + programLog(program_.id()));
  }
}

GLint ShaderProgram::location(const char* uniform) const {
  auto found = locations_.find(uniform);
  if (found != locations_.end()) return found->second;
  const GLint location = glGetUniformLocation(program_.id(), uniform);
  locations_.emplace(uniform, location);
  return location;
}

void ShaderProgram::set(const char* uniform, int value) const {
  glUniform1i(location(uniform), value);
}

void ShaderProgram::set(const char* uniform, float value) const {
  glUniform1f(location(uniform), value);
}

void ShaderProgram::set(const char* uniform, const glm::vec2& value) const {
  glUniform2fv(location(uniform), 1, glm::value_ptr(value));
}

void ShaderProgram::set(const char* uniform, const glm::vec3& value) const {
  glUniform3fv(location(uniform), 1, glm::value_ptr(value));
}

void ShaderProgram::set(const char* uniform, const glm::mat3& value) const {
  glUniformMatrix3fv(location(uniform), 1, GL_FALSE, glm::value_ptr(value));
}

void ShaderProgram::set(const char* uniform, const glm::mat4& value) const {
  glUniformMatrix4fv(location(uniform), 1, GL_FALSE, glm::value_ptr(value));
}

}  // namespace n3dmm
