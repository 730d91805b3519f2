#pragma once

// An OpenGL 3.3 core context behind one small interface, so the tile renderer
// (and later the review GUI) never knows whether it runs headless on OSMesa or
// in a GLFW window. Rendering always goes to framebuffer objects; the default
// framebuffer is not used. Room for an EGL surfaceless backend, since Mesa 25
// dropped OSMesa: one more implementation of GlContext.

#include <functional>
#include <memory>
#include <string>

namespace flue::render {

enum class GlBackend {
  kOsMesa,  // headless, Mesa's software rasteriser (llvmpipe)
  kGlfw,    // a hidden GLFW window: the desktop's GPU driver; needs a display
};

// "osmesa" / "glfw".
std::string ToString(GlBackend backend);

class GlContext {
 public:
  virtual ~GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // The address of a GL entry point, nullptr when the driver lacks it.
  virtual void* ProcAddress(const char* name) const = 0;
  // Makes this context current on the calling thread.
  virtual void MakeCurrent() = 0;
  GlBackend backend() const { return backend_; }
  // GL_VERSION and GL_RENDERER, e.g. "4.5 (Core Profile) Mesa 22.3.6, llvmpipe".
  const std::string& description() const { return description_; }

 protected:
  explicit GlContext(GlBackend backend) : backend_(backend) {}
  void set_description(std::string text) { description_ = std::move(text); }

 private:
  GlBackend backend_;
  std::string description_;
};

// A context someone else created and made current (the review GUI's GLFW
// window, or an OSMesa context it renders into): entry points through
// `proc_address`; MakeCurrent does nothing.
class BorrowedGlContext final : public GlContext {
 public:
  BorrowedGlContext(GlBackend backend, std::function<void*(const char*)> proc_address)
      : GlContext(backend), proc_(std::move(proc_address)) {}
  void* ProcAddress(const char* name) const override { return proc_(name); }
  void MakeCurrent() override {}

 private:
  std::function<void*(const char*)> proc_;
};

// Creates a current context. Throws flue::Error naming the backend and what to
// do (install libosmesa6, run under a display) when it cannot be created.
std::unique_ptr<GlContext> CreateGlContext(GlBackend backend);

}  // namespace flue::render
