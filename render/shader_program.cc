#include "render/shader_program.h"

#include <algorithm>
#include <vector>

#include "io/error.h"
#include "render/shaders.h"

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
  Link({{GL_VERTEX_SHADER, vertex_file}, {GL_FRAGMENT_SHADER, fragment_file}});
}

ShaderProgram::ShaderProgram(const GlFunctions& gl, const std::string& compute_file) : gl_(gl) {
  Link({{GL_COMPUTE_SHADER, compute_file}});
}

void ShaderProgram::Link(const std::vector<std::pair<GLenum, std::string>>& stages) {
  std::vector<GLuint> shaders;
  try {
    for (const auto& [type, file] : stages) shaders.push_back(Compile(gl_, type, file));
  } catch (...) {
    for (const GLuint shader : shaders) gl_.DeleteShader(shader);
    throw;
  }
  program_ = gl_.CreateProgram();
  for (const GLuint shader : shaders) gl_.AttachShader(program_, shader);
  gl_.LinkProgram(program_);
  for (const GLuint shader : shaders) gl_.DeleteShader(shader);
  GLint ok = GL_FALSE;
  gl_.GetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    std::string message = "shaders";
    for (const auto& stage : stages) message += (message == "shaders" ? " " : " + ") + stage.second;
    message += stages.size() > 1 ? " do not link: " : " does not link: ";
    message += InfoLog(program_, gl_.GetProgramiv, gl_.GetProgramInfoLog);
    gl_.DeleteProgram(program_);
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
