#include "app/review/platform.h"

#include <iostream>

#define GLFW_INCLUDE_NONE  // GL comes through flue's loader (gui_renderer)
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "backends/imgui_impl_glfw.h"
#include "io/error.h"

namespace flue::review {

WindowPlatform::WindowPlatform(int width, int height, bool vsync) {
  glfwSetErrorCallback([](int code, const char* text) {
    std::cerr << "flue-review: GLFW error " << code << ": " << text << "\n";
  });
  if (!glfwInit())
    throw Error(
        "cannot open a window (no display? run under a desktop, or use --offscreen with "
        "--script)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  window_ = glfwCreateWindow(width, height, "flue-review", nullptr, nullptr);
  if (window_ == nullptr) {
    glfwTerminate();
    throw Error("cannot create an OpenGL 3.3 window");
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(vsync ? 1 : 0);
  ImGui_ImplGlfw_InitForOpenGL(window_, true);
}

WindowPlatform::~WindowPlatform() {
  ImGui_ImplGlfw_Shutdown();
  glfwDestroyWindow(window_);
  glfwTerminate();
}

bool WindowPlatform::ShouldClose() { return glfwWindowShouldClose(window_) != 0; }

void WindowPlatform::NewFrame() {
  glfwPollEvents();
  ImGui_ImplGlfw_NewFrame();
}

Eigen::Vector2i WindowPlatform::FramebufferSize() {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return {w, h};
}

void WindowPlatform::Present() { glfwSwapBuffers(window_); }

void* WindowPlatform::ProcAddress(const char* name) {
  return reinterpret_cast<void*>(glfwGetProcAddress(name));
}

OffscreenPlatform::OffscreenPlatform(int width, int height)
    : context_(render::CreateGlContext(render::GlBackend::kOsMesa)), size_(width, height) {}

void OffscreenPlatform::NewFrame() {
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(static_cast<float>(size_.x()), static_cast<float>(size_.y()));
  io.DisplayFramebufferScale = ImVec2(1, 1);
  io.DeltaTime = 1.0f / 60;
}

}  // namespace flue::review
