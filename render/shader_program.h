#pragma once

// A linked GLSL program from embedded shader files, deleted with the object.

#include <string>
#include <utility>
#include <vector>

#include "render/gl_functions.h"

namespace flue::render {

class ShaderProgram {
 public:
  // Throws flue::Error with the driver's compile or link log and the file name.
  ShaderProgram(const GlFunctions& gl, const std::string& vertex_file,
                const std::string& fragment_file);
  // A compute program (GL 4.3 or ARB_compute_shader).
  ShaderProgram(const GlFunctions& gl, const std::string& compute_file);
  ~ShaderProgram();
  ShaderProgram(const ShaderProgram&) = delete;
  ShaderProgram& operator=(const ShaderProgram&) = delete;

  GLuint id() const { return program_; }
  // Throws flue::Error when the program has no such active uniform.
  GLint Uniform(const char* name) const;

 private:
  void Link(const std::vector<std::pair<GLenum, std::string>>& stages);
  const GlFunctions& gl_;
  GLuint program_ = 0;
};

}  // namespace flue::render
