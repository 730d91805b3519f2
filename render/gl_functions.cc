#include "render/gl_functions.h"

#include <cstdio>
#include <string>

#include "io/error.h"

namespace flue::render {
namespace {

template <typename Pointer>
void LoadOptional(const GlContext& context, const char* name, Pointer& pointer) {
  pointer = reinterpret_cast<Pointer>(context.ProcAddress(name));
}

template <typename Pointer>
void Load(const GlContext& context, const char* name, Pointer& pointer) {
  LoadOptional(context, name, pointer);
  if (pointer == nullptr) {
    std::string message = "the OpenGL driver lacks ";
    message += name;
    message += " (flue needs OpenGL 3.3 core)";
    throw Error(message);
  }
}

}  // namespace

GlFunctions::GlFunctions(const GlContext& context) {
  Load(context, "glGetString", GetString);
  Load(context, "glGetError", GetError);
  Load(context, "glGetIntegerv", GetIntegerv);
  Load(context, "glViewport", Viewport);
  Load(context, "glEnable", Enable);
  Load(context, "glDisable", Disable);
  Load(context, "glDepthFunc", DepthFunc);
  Load(context, "glFinish", Finish);
  Load(context, "glPixelStorei", PixelStorei);
  Load(context, "glReadPixels", ReadPixels);
  Load(context, "glReadBuffer", ReadBuffer);
  Load(context, "glDrawBuffers", DrawBuffers);
  Load(context, "glClearBufferfv", ClearBufferfv);
  Load(context, "glDrawArrays", DrawArrays);
  Load(context, "glGenFramebuffers", GenFramebuffers);
  Load(context, "glDeleteFramebuffers", DeleteFramebuffers);
  Load(context, "glBindFramebuffer", BindFramebuffer);
  Load(context, "glFramebufferRenderbuffer", FramebufferRenderbuffer);
  Load(context, "glCheckFramebufferStatus", CheckFramebufferStatus);
  Load(context, "glGenRenderbuffers", GenRenderbuffers);
  Load(context, "glDeleteRenderbuffers", DeleteRenderbuffers);
  Load(context, "glBindRenderbuffer", BindRenderbuffer);
  Load(context, "glRenderbufferStorage", RenderbufferStorage);
  Load(context, "glGenBuffers", GenBuffers);
  Load(context, "glDeleteBuffers", DeleteBuffers);
  Load(context, "glBindBuffer", BindBuffer);
  Load(context, "glBufferData", BufferData);
  Load(context, "glGenVertexArrays", GenVertexArrays);
  Load(context, "glDeleteVertexArrays", DeleteVertexArrays);
  Load(context, "glBindVertexArray", BindVertexArray);
  Load(context, "glEnableVertexAttribArray", EnableVertexAttribArray);
  Load(context, "glVertexAttribPointer", VertexAttribPointer);
  Load(context, "glCreateShader", CreateShader);
  Load(context, "glDeleteShader", DeleteShader);
  Load(context, "glShaderSource", ShaderSource);
  Load(context, "glCompileShader", CompileShader);
  Load(context, "glGetShaderiv", GetShaderiv);
  Load(context, "glGetShaderInfoLog", GetShaderInfoLog);
  Load(context, "glCreateProgram", CreateProgram);
  Load(context, "glDeleteProgram", DeleteProgram);
  Load(context, "glAttachShader", AttachShader);
  Load(context, "glBindAttribLocation", BindAttribLocation);
  Load(context, "glBindFragDataLocation", BindFragDataLocation);
  Load(context, "glLinkProgram", LinkProgram);
  Load(context, "glGetProgramiv", GetProgramiv);
  Load(context, "glGetProgramInfoLog", GetProgramInfoLog);
  Load(context, "glUseProgram", UseProgram);
  Load(context, "glGetUniformLocation", GetUniformLocation);
  Load(context, "glUniform2f", Uniform2f);
  Load(context, "glUniformMatrix4fv", UniformMatrix4fv);
  Load(context, "glUniform1i", Uniform1i);
  Load(context, "glGenTextures", GenTextures);
  Load(context, "glDeleteTextures", DeleteTextures);
  Load(context, "glBindTexture", BindTexture);
  Load(context, "glActiveTexture", ActiveTexture);
  Load(context, "glTexImage2D", TexImage2D);
  Load(context, "glTexParameteri", TexParameteri);
  Load(context, "glScissor", Scissor);
  Load(context, "glBlendEquation", BlendEquation);
  Load(context, "glBlendFuncSeparate", BlendFuncSeparate);
  Load(context, "glDrawElements", DrawElements);
  LoadOptional(context, "glDispatchCompute", DispatchCompute);
  LoadOptional(context, "glMemoryBarrier", MemoryBarrier);
  LoadOptional(context, "glBindBufferBase", BindBufferBase);
  LoadOptional(context, "glGetBufferSubData", GetBufferSubData);
  LoadOptional(context, "glClearBufferData", ClearBufferData);
  LoadOptional(context, "glUniform4i", Uniform4i);
  LoadOptional(context, "glUniform1f", Uniform1f);
  LoadOptional(context, "glGetStringi", GetStringi);
}

bool GlFunctions::HasCompute() const {
  return DispatchCompute && MemoryBarrier && BindBufferBase && GetBufferSubData &&
         ClearBufferData && Uniform4i && Uniform1f && GetStringi;
}

void ThrowOnGlError(const GlFunctions& gl, const char* where) {
  const GLenum error = gl.GetError();
  if (error == GL_NO_ERROR) return;
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", error);
  std::string message = "OpenGL error ";
  message += code;
  message += " in ";
  message += where;
  throw Error(message);
}

}  // namespace flue::render
