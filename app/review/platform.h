#pragma once

// Where flue-review's frames go: a GLFW window (events, a swap chain) or,
// headless, an OSMesa context whose frames go to a framebuffer object (scripts
// only: there is no one to click). The app draws the same either way.

#include <memory>

#include <Eigen/Core>

#include "render/gl_context.h"

struct GLFWwindow;

namespace flue::review {

class Platform {
 public:
  virtual ~Platform() = default;
  virtual bool ShouldClose() = 0;
  // Events and ImGui's display size, time step and input for the next frame.
  virtual void NewFrame() = 0;
  virtual Eigen::Vector2i FramebufferSize() = 0;
  virtual void Present() = 0;
  virtual void* ProcAddress(const char* name) = 0;
  // True when nothing shows the frames (the app renders into its own
  // framebuffer object and stops when the script ends).
  virtual bool headless() const = 0;
};

// A resizable window with a GL 3.3 core context, ImGui's GLFW backend on it.
// Needs the ImGui context. flue::Error when there is no display or no such
// context.
class WindowPlatform final : public Platform {
 public:
  WindowPlatform(int width, int height, bool vsync);
  ~WindowPlatform() override;
  WindowPlatform(const WindowPlatform&) = delete;
  WindowPlatform& operator=(const WindowPlatform&) = delete;
  bool ShouldClose() override;
  void NewFrame() override;
  Eigen::Vector2i FramebufferSize() override;
  void Present() override;
  void* ProcAddress(const char* name) override;
  bool headless() const override { return false; }

 private:
  GLFWwindow* window_ = nullptr;
};

// OSMesa at a fixed size, 60 frames a second of ImGui time. flue::Error when
// OSMesa cannot make a context.
class OffscreenPlatform final : public Platform {
 public:
  OffscreenPlatform(int width, int height);
  bool ShouldClose() override { return false; }
  void NewFrame() override;
  Eigen::Vector2i FramebufferSize() override { return size_; }
  void Present() override {}
  void* ProcAddress(const char* name) override { return context_->ProcAddress(name); }
  bool headless() const override { return true; }

 private:
  std::unique_ptr<render::GlContext> context_;
  Eigen::Vector2i size_;
};

}  // namespace flue::review
