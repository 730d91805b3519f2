#include "app/render/shader_program.h"

#include <algorithm>
#include <vector>

#include "app/render/shaders.h"
#include "io/error.h"

namespace flue::render {
namespace {

// The driver's log of a shader or program (glGet{Shader,Program}iv and InfoLog
// share their signatures).
std::string InfoLog(GLuint id, PFNGLGETSHADERIVPROC get_iv, PFNGLGETSHADERINFOLOGPROC get_log) {
  GLint length = 0;
  get_iv(id, GL_INFO_LOG_LENGTH, &length);
  std::vector<char> log(static_cast<std::size_t>(std::max(length, 1)), '\0');
  get_log(id, length, nullptr, log.data());
  return log.data();
}

GLuint Compile(const GlFunctions& gl, GLenum type, const std::string& file) {
  const char* source = EmbeddedShader(file);
  if (source == nullptr) throw Error("no embedded shader named " + file);
  const GLuint shader = gl.CreateShader(type);
  gl.ShaderSource(shader, 1, &source, nullptr);
  gl.CompileShader(shader);
  GLint ok = GL_FALSE;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    std::string message = "shaders/";
    message += file;
    message += " does not compile: ";
    message += InfoLog(shader, gl.GetShaderiv, gl.GetShaderInfoLog);
    gl.DeleteShader(shader);
    throw Error(message);
  }
  return shader;
}

}  // namespace

ShaderProgram::ShaderProgram(const GlFunctions& gl, const std::string& vertex_file,
                             const std::string& fragment_file)
    : gl_(gl) {
  const GLuint vertex = Compile(gl, GL_VERTEX_SHADER, vertex_file);
  GLuint fragment = 0;
  try {
    fragment = Compile(gl, GL_FRAGMENT_SHADER, fragment_file);
  } catch (...) {
    gl.DeleteShader(vertex);
    throw;
  }
  program_ = gl.CreateProgram();
  gl.AttachShader(program_, vertex);
  gl.AttachShader(program_, fragment);
  gl.LinkProgram(program_);
  gl.DeleteShader(vertex);
  gl.DeleteShader(fragment);
  GLint ok = GL_FALSE;
  gl.GetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    std::string message = "shaders ";
    message += vertex_file + " + " + fragment_file;
    message += " do not link: ";
    message += InfoLog(program_, gl.GetProgramiv, gl.GetProgramInfoLog);
    gl.DeleteProgram(program_);
    throw Error(message);
  }
}

ShaderProgram::~ShaderProgram() { gl_.DeleteProgram(program_); }

GLint ShaderProgram::Uniform(const char* name) const {
  const GLint location = gl_.GetUniformLocation(program_, name);
  if (location < 0) {
    std::string message = "shader program has no uniform ";
    message += name;
    throw Error(message);
  }
  return location;
}

}  // namespace flue::render
