#include "render/gl_context.h"

#include <mutex>
#include <vector>

// osmesa.h brings GL/gl.h (1.1 only): this file must not see glcorearb.h.
#include <GL/osmesa.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "io/error.h"

namespace flue::render {
namespace {

std::string Describe(const GlContext& context) {
  using GetStringFn = const GLubyte* (*)(GLenum);
  const auto get_string = reinterpret_cast<GetStringFn>(context.ProcAddress("glGetString"));
  if (get_string == nullptr) return "unknown";
  const auto text = [&](GLenum what) {
    const GLubyte* s = get_string(what);
    return s == nullptr ? std::string("?") : std::string(reinterpret_cast<const char*>(s));
  };
  std::string out = text(GL_VERSION);
  out += ", ";
  out += text(GL_RENDERER);
  return out;
}

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext() : GlContext(GlBackend::kOsMesa) {
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              3,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              3,
                              0};
    context_ = OSMesaCreateContextAttribs(attributes, nullptr);
    if (context_ == nullptr)
      throw Error(
          "OSMesa could not create an OpenGL 3.3 core context (install libosmesa6 from Mesa "
          ">= 12, or use --gl glfw on a desktop)");
    MakeCurrent();
    set_description(Describe(*this));
  }
  ~OsMesaContext() override { OSMesaDestroyContext(context_); }

  void* ProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
  }
  // Rendering goes to framebuffer objects; OSMesa still wants a buffer to bind.
  void MakeCurrent() override {
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1))
      throw Error("OSMesa could not make its context current");
  }

 private:
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_ = std::vector<unsigned char>(4, 0);
};

// GLFW's state is per process: initialised with the first window, ended with
// the last.
class GlfwLibrary {
 public:
  static void Acquire() {
    std::lock_guard<std::mutex> lock(Mutex());
    if (Count()++ > 0) return;
    if (glfwInit() != GLFW_TRUE) {
      Count() = 0;
      const char* why = nullptr;
      glfwGetError(&why);
      std::string message = "GLFW could not start (";
      message += why != nullptr ? why : "no reason given";
      message += "); without a display use --gl osmesa";
      throw Error(message);
    }
  }
  static void Release() {
    std::lock_guard<std::mutex> lock(Mutex());
    if (--Count() == 0) glfwTerminate();
  }

 private:
  static std::mutex& Mutex() {
    static std::mutex mutex;
    return mutex;
  }
  static int& Count() {
    static int count = 0;
    return count;
  }
};

class GlfwContext final : public GlContext {
 public:
  GlfwContext() : GlContext(GlBackend::kGlfw) {
    GlfwLibrary::Acquire();
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    window_ = glfwCreateWindow(16, 16, "flue", nullptr, nullptr);
    if (window_ == nullptr) {
      GlfwLibrary::Release();
      throw Error("GLFW could not create an OpenGL 3.3 core context; use --gl osmesa");
    }
    MakeCurrent();
    set_description(Describe(*this));
  }
  ~GlfwContext() override {
    glfwDestroyWindow(window_);
    GlfwLibrary::Release();
  }

  void* ProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(glfwGetProcAddress(name));
  }
  void MakeCurrent() override { glfwMakeContextCurrent(window_); }

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace

std::string ToString(GlBackend backend) {
  return backend == GlBackend::kOsMesa ? "osmesa" : "glfw";
}

std::unique_ptr<GlContext> CreateGlContext(GlBackend backend) {
  if (backend == GlBackend::kGlfw) return std::make_unique<GlfwContext>();
  return std::make_unique<OsMesaContext>();
}

}  // namespace flue::render
