#pragma once

// Draws Dear ImGui's draw lists and owns flue-review's textures through flue's
// GL loader (render/gl_functions), so that one renderer serves a GLFW
// window and a headless OSMesa context alike. Debian's ImGui OpenGL3 backend
// cannot: its loader takes entry points from libGL.so.1, which has no OSMesa
// context behind it. Written by hand after that backend's design (one shader,
// one vertex and one index buffer, a scissor per command).

#include <functional>
#include <memory>

#include <opencv2/core.hpp>

struct ImDrawData;

namespace flue::review {

class GuiRenderer {
 public:
  // Needs a current GL 3.3 context; `proc_address` loads its entry points.
  // Builds ImGui's font texture (the ImGui context must exist). Throws
  // flue::Error when the driver lacks an entry point or the shaders fail.
  explicit GuiRenderer(std::function<void*(const char*)> proc_address);
  ~GuiRenderer();
  GuiRenderer(const GuiRenderer&) = delete;
  GuiRenderer& operator=(const GuiRenderer&) = delete;

  // RGBA textures (8 bits a channel, linear filtering, clamped).
  unsigned CreateTexture(const cv::Mat& bgr);  // BGR or grey, converted
  void DeleteTexture(unsigned id);

  // The current framebuffer: cleared, then the draw lists over what is there.
  void Clear(int width, int height);
  void Render(const ImDrawData* data, int width, int height);
  void Finish();
  // The current framebuffer's pixels, top row first, BGR.
  cv::Mat ReadPixels(int width, int height);

  // A framebuffer object of this size (colour and depth) to render into
  // headless; bound until destroyed.
  class Offscreen {
   public:
    Offscreen(GuiRenderer& renderer, int width, int height);
    ~Offscreen();
    Offscreen(const Offscreen&) = delete;
    Offscreen& operator=(const Offscreen&) = delete;

   private:
    GuiRenderer& renderer_;
    unsigned fbo_ = 0, colour_ = 0, depth_ = 0;
  };

 private:
  struct Gl;
  std::unique_ptr<Gl> gl_;
};

}  // namespace flue::review
