#include "app/review/gui_renderer.h"

#include <cstdint>
#include <vector>

#include <imgui.h>
#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "render/gl_context.h"
#include "render/gl_functions.h"
#include "render/shader_program.h"

namespace flue::review {

struct GuiRenderer::Gl {
  explicit Gl(std::function<void*(const char*)> proc)
      : context(render::GlBackend::kGlfw, std::move(proc)),
        f(context),
        program(f, "review_gui.vert", "review_gui.frag") {
    f.GenVertexArrays(1, &vao);
    f.GenBuffers(1, &vbo);
    f.GenBuffers(1, &ibo);
  }
  ~Gl() {
    f.DeleteBuffers(1, &ibo);
    f.DeleteBuffers(1, &vbo);
    f.DeleteVertexArrays(1, &vao);
    if (font != 0) f.DeleteTextures(1, &font);
  }
  render::BorrowedGlContext context;
  render::GlFunctions f;
  render::ShaderProgram program;
  GLuint vao = 0, vbo = 0, ibo = 0, font = 0;
};

namespace {

GLuint Texture(const render::GlFunctions& f, int width, int height, const void* rgba) {
  GLuint id = 0;
  f.GenTextures(1, &id);
  f.BindTexture(GL_TEXTURE_2D, id);
  f.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  f.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  f.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  f.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  f.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  f.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
  return id;
}

}  // namespace

GuiRenderer::GuiRenderer(std::function<void*(const char*)> proc_address)
    : gl_(std::make_unique<Gl>(std::move(proc_address))) {
  unsigned char* pixels = nullptr;
  int width = 0, height = 0;
  ImGui::GetIO().Fonts->GetTexDataAsRGBA32(&pixels, &width, &height);
  gl_->font = Texture(gl_->f, width, height, pixels);
  ImGui::GetIO().Fonts->SetTexID(
      reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(gl_->font)));
  render::ThrowOnGlError(gl_->f, "building the GUI's font texture");
}

GuiRenderer::~GuiRenderer() = default;

unsigned GuiRenderer::CreateTexture(const cv::Mat& bgr) {
  cv::Mat rgba;
  cv::cvtColor(bgr, rgba, bgr.channels() == 1 ? cv::COLOR_GRAY2RGBA : cv::COLOR_BGR2RGBA);
  return Texture(gl_->f, rgba.cols, rgba.rows, rgba.data);
}

void GuiRenderer::DeleteTexture(unsigned id) {
  const GLuint t = id;
  if (t != 0) gl_->f.DeleteTextures(1, &t);
}

void GuiRenderer::Clear(int width, int height) {
  const float background[4] = {0.12f, 0.12f, 0.13f, 1.f};
  const float far = 1.f;
  gl_->f.Viewport(0, 0, width, height);
  gl_->f.ClearBufferfv(GL_COLOR, 0, background);
  gl_->f.ClearBufferfv(GL_DEPTH, 0, &far);
}

void GuiRenderer::Render(const ImDrawData* data, int width, int height) {
  render::GlFunctions& f = gl_->f;
  if (data == nullptr || width <= 0 || height <= 0) return;
  f.Viewport(0, 0, width, height);
  f.Enable(GL_BLEND);
  f.BlendEquation(GL_FUNC_ADD);
  f.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  f.Disable(GL_CULL_FACE);
  f.Disable(GL_DEPTH_TEST);
  f.Enable(GL_SCISSOR_TEST);
  f.UseProgram(gl_->program.id());
  // Window pixels (y down) to clip space; framebuffer pixels per window pixel
  // from ImGui's scale.
  const ImVec2 pos = data->DisplayPos, size = data->DisplaySize;
  const float l = pos.x, r = pos.x + size.x, t = pos.y, b = pos.y + size.y;
  const float clip_from_window[16] = {
      2 / (r - l),       0, 0, 0, 0, 2 / (t - b), 0, 0, 0, 0, -1, 0, (r + l) / (l - r),
      (t + b) / (b - t), 0, 1};
  f.UniformMatrix4fv(gl_->program.Uniform("clip_from_window"), 1, GL_FALSE, clip_from_window);
  f.Uniform1i(gl_->program.Uniform("image"), 0);
  f.ActiveTexture(GL_TEXTURE0);
  f.BindVertexArray(gl_->vao);
  f.BindBuffer(GL_ARRAY_BUFFER, gl_->vbo);
  f.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, gl_->ibo);
  f.EnableVertexAttribArray(0);
  f.EnableVertexAttribArray(1);
  f.EnableVertexAttribArray(2);
  f.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(ImDrawVert),
                        reinterpret_cast<const void*>(offsetof(ImDrawVert, pos)));
  f.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(ImDrawVert),
                        reinterpret_cast<const void*>(offsetof(ImDrawVert, uv)));
  f.VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(ImDrawVert),
                        reinterpret_cast<const void*>(offsetof(ImDrawVert, col)));
  const ImVec2 scale = data->FramebufferScale;
  for (int n = 0; n < data->CmdListsCount; ++n) {
    const ImDrawList* list = data->CmdLists[n];
    f.BufferData(
        GL_ARRAY_BUFFER,
        static_cast<GLsizeiptr>(list->VtxBuffer.Size) * static_cast<GLsizeiptr>(sizeof(ImDrawVert)),
        list->VtxBuffer.Data, GL_STREAM_DRAW);
    f.BufferData(
        GL_ELEMENT_ARRAY_BUFFER,
        static_cast<GLsizeiptr>(list->IdxBuffer.Size) * static_cast<GLsizeiptr>(sizeof(ImDrawIdx)),
        list->IdxBuffer.Data, GL_STREAM_DRAW);
    for (int c = 0; c < list->CmdBuffer.Size; ++c) {
      const ImDrawCmd& cmd = list->CmdBuffer[c];
      if (cmd.UserCallback != nullptr) {
        if (cmd.UserCallback != ImDrawCallback_ResetRenderState) cmd.UserCallback(list, &cmd);
        continue;
      }
      const float x0 = (cmd.ClipRect.x - pos.x) * scale.x, y0 = (cmd.ClipRect.y - pos.y) * scale.y;
      const float x1 = (cmd.ClipRect.z - pos.x) * scale.x, y1 = (cmd.ClipRect.w - pos.y) * scale.y;
      if (x1 <= x0 || y1 <= y0) continue;
      f.Scissor(static_cast<GLint>(x0), static_cast<GLint>(static_cast<float>(height) - y1),
                static_cast<GLsizei>(x1 - x0), static_cast<GLsizei>(y1 - y0));
      f.BindTexture(GL_TEXTURE_2D,
                    static_cast<GLuint>(reinterpret_cast<std::intptr_t>(cmd.GetTexID())));
      f.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(cmd.ElemCount),
                     sizeof(ImDrawIdx) == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT,
                     reinterpret_cast<const void*>(cmd.IdxOffset * sizeof(ImDrawIdx)));
    }
  }
  f.Disable(GL_SCISSOR_TEST);
  f.Disable(GL_BLEND);
  f.BindVertexArray(0);
  f.UseProgram(0);
}

void GuiRenderer::Finish() { gl_->f.Finish(); }

cv::Mat GuiRenderer::ReadPixels(int width, int height) {
  cv::Mat rgba(height, width, CV_8UC4);
  gl_->f.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl_->f.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  render::ThrowOnGlError(gl_->f, "reading the screenshot");
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  cv::flip(bgr, bgr, 0);
  return bgr;
}

GuiRenderer::Offscreen::Offscreen(GuiRenderer& renderer, int width, int height)
    : renderer_(renderer) {
  render::GlFunctions& f = renderer_.gl_->f;
  f.GenFramebuffers(1, &fbo_);
  f.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  f.GenRenderbuffers(1, &colour_);
  f.BindRenderbuffer(GL_RENDERBUFFER, colour_);
  f.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
  f.GenRenderbuffers(1, &depth_);
  f.BindRenderbuffer(GL_RENDERBUFFER, depth_);
  f.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  if (f.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("the offscreen framebuffer is incomplete");
  const GLenum buffers[1] = {GL_COLOR_ATTACHMENT0};
  f.DrawBuffers(1, buffers);
  f.ReadBuffer(GL_COLOR_ATTACHMENT0);
}

GuiRenderer::Offscreen::~Offscreen() {
  render::GlFunctions& f = renderer_.gl_->f;
  f.BindFramebuffer(GL_FRAMEBUFFER, 0);
  f.DeleteRenderbuffers(1, &depth_);
  f.DeleteRenderbuffers(1, &colour_);
  f.DeleteFramebuffers(1, &fbo_);
}

}  // namespace flue::review
