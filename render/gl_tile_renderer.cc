#include "render/gl_tile_renderer.h"

#include <cstddef>
#include <limits>

#include "io/error.h"
#include "render/gl_functions.h"
#include "render/shader_program.h"

namespace flue::render {

struct GlTileRenderer::Gl {
  explicit Gl(GlContext& context)
      : context(context), f(context), program(f, "unwrap_tile.vert", "unwrap_tile.frag") {}
  GlContext& context;
  GlFunctions f;
  ShaderProgram program;
  cv::Size max_tile;
  GLint tile_size_uniform = -1, textured_uniform = -1, atlas_uniform = -1;
  GLuint texture = 0;
  bool textured = false;
  GLuint framebuffer = 0, vertex_array = 0, vertex_buffer = 0;
  GLuint renderbuffers[3] = {0, 0, 0};  // colour, value, depth
};

GlTileRenderer::GlTileRenderer(GlContext& context, const cv::Size& max_tile) {
  context.MakeCurrent();
  gl_ = std::make_unique<Gl>(context);
  Gl& g = *gl_;
  const GlFunctions& f = g.f;
  g.max_tile = max_tile;
  GLint limits[2] = {0, 0};
  f.GetIntegerv(GL_MAX_VIEWPORT_DIMS, limits);
  if (max_tile.width <= 0 || max_tile.height <= 0 || max_tile.width > limits[0] ||
      max_tile.height > limits[1]) {
    std::string message = "tiles of ";
    message += std::to_string(max_tile.width) + "x" + std::to_string(max_tile.height);
    message += " px exceed the GL viewport limit of ";
    message += std::to_string(limits[0]) + "x" + std::to_string(limits[1]);
    message += "; use smaller tiles";
    throw InputError(message);
  }
  g.tile_size_uniform = g.program.Uniform("tile_size_px");
  g.textured_uniform = g.program.Uniform("textured");
  g.atlas_uniform = g.program.Uniform("atlas");

  f.GenRenderbuffers(3, g.renderbuffers);
  const GLenum formats[3] = {GL_RGBA8, GL_R32F, GL_DEPTH_COMPONENT32F};
  for (int i = 0; i < 3; ++i) {
    f.BindRenderbuffer(GL_RENDERBUFFER, g.renderbuffers[i]);
    f.RenderbufferStorage(GL_RENDERBUFFER, formats[i], max_tile.width, max_tile.height);
  }
  f.GenFramebuffers(1, &g.framebuffer);
  f.BindFramebuffer(GL_FRAMEBUFFER, g.framebuffer);
  f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                            g.renderbuffers[0]);
  f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER,
                            g.renderbuffers[1]);
  f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                            g.renderbuffers[2]);
  if (f.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("the GL driver cannot render to RGBA8 + R32F + depth32F framebuffers");
  const GLenum targets[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  f.DrawBuffers(2, targets);

  f.GenVertexArrays(1, &g.vertex_array);
  f.BindVertexArray(g.vertex_array);
  f.GenBuffers(1, &g.vertex_buffer);
  f.BindBuffer(GL_ARRAY_BUFFER, g.vertex_buffer);
  const auto stride = static_cast<GLsizei>(sizeof(TileVertex));
  // GL takes attribute offsets into the bound buffer as pointers.
  const auto at = [](std::size_t offset) {
    return reinterpret_cast<const void*>(offset);  // NOLINT(performance-no-int-to-ptr)
  };
  f.EnableVertexAttribArray(0);
  f.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, at(offsetof(TileVertex, x)));
  f.EnableVertexAttribArray(1);
  f.VertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, stride, at(offsetof(TileVertex, depth)));
  f.EnableVertexAttribArray(2);
  f.VertexAttribPointer(2, 3, GL_UNSIGNED_BYTE, GL_TRUE, stride, at(offsetof(TileVertex, rgb)));
  f.EnableVertexAttribArray(3);
  f.VertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, stride, at(offsetof(TileVertex, value)));
  f.EnableVertexAttribArray(4);
  f.VertexAttribPointer(4, 2, GL_FLOAT, GL_FALSE, stride, at(offsetof(TileVertex, s)));
  f.Enable(GL_DEPTH_TEST);
  f.DepthFunc(GL_LESS);
  ThrowOnGlError(f, "setting up the tile renderer");
}

GlTileRenderer::~GlTileRenderer() {
  Gl& g = *gl_;
  g.context.MakeCurrent();
  g.f.DeleteBuffers(1, &g.vertex_buffer);
  g.f.DeleteVertexArrays(1, &g.vertex_array);
  g.f.DeleteFramebuffers(1, &g.framebuffer);
  g.f.DeleteRenderbuffers(3, g.renderbuffers);
  if (g.texture != 0) g.f.DeleteTextures(1, &g.texture);
}

void GlTileRenderer::SetTexture(const cv::Mat& texture) {
  Gl& g = *gl_;
  const GlFunctions& f = g.f;
  g.context.MakeCurrent();
  g.textured = !texture.empty();
  if (!g.textured) return;
  if (texture.type() != CV_8UC3) throw InputError("the wall texture must be 8-bit colour");
  GLint limit = 0;
  f.GetIntegerv(GL_MAX_TEXTURE_SIZE, &limit);
  if (texture.cols > limit || texture.rows > limit)
    throw InputError("the texture (" + std::to_string(texture.cols) + "x" +
                     std::to_string(texture.rows) + " px) exceeds the GL limit of " +
                     std::to_string(limit) + " px a side");
  if (g.texture == 0) f.GenTextures(1, &g.texture);
  f.ActiveTexture(GL_TEXTURE0);
  f.BindTexture(GL_TEXTURE_2D, g.texture);
  const cv::Mat packed = texture.isContinuous() ? texture : texture.clone();
  f.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  f.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, packed.cols, packed.rows, 0, GL_BGR, GL_UNSIGNED_BYTE,
               packed.data);
  f.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  f.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  f.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  f.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  ThrowOnGlError(f, "uploading the wall texture");
}

TileLayers GlTileRenderer::Render(const std::vector<TileVertex>& vertices,
                                  const cv::Size& tile_size) {
  Gl& g = *gl_;
  const GlFunctions& f = g.f;
  if (tile_size.width <= 0 || tile_size.height <= 0 || tile_size.width > g.max_tile.width ||
      tile_size.height > g.max_tile.height)
    throw InputError("tile larger than the renderer's framebuffer");
  g.context.MakeCurrent();
  f.BindFramebuffer(GL_FRAMEBUFFER, g.framebuffer);
  f.Viewport(0, 0, tile_size.width, tile_size.height);
  const GLfloat black[4] = {0, 0, 0, 0};
  const GLfloat nan[4] = {std::numeric_limits<float>::quiet_NaN(), 0, 0, 0};
  const GLfloat far = 1.0f;
  f.ClearBufferfv(GL_COLOR, 0, black);
  f.ClearBufferfv(GL_COLOR, 1, nan);
  f.ClearBufferfv(GL_DEPTH, 0, &far);
  f.UseProgram(g.program.id());
  f.Uniform2f(g.tile_size_uniform, static_cast<float>(tile_size.width),
              static_cast<float>(tile_size.height));
  f.Uniform1i(g.textured_uniform, g.textured ? 1 : 0);
  if (g.textured) {
    f.ActiveTexture(GL_TEXTURE0);
    f.BindTexture(GL_TEXTURE_2D, g.texture);
    f.Uniform1i(g.atlas_uniform, 0);
  }
  f.BindVertexArray(g.vertex_array);
  f.BindBuffer(GL_ARRAY_BUFFER, g.vertex_buffer);
  f.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(TileVertex)),
               vertices.data(), GL_STREAM_DRAW);
  if (!vertices.empty()) f.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices.size()));

  TileLayers out;
  out.colour.create(tile_size, CV_8UC3);
  out.value.create(tile_size, CV_32FC1);
  f.PixelStorei(GL_PACK_ALIGNMENT, 1);
  f.ReadBuffer(GL_COLOR_ATTACHMENT0);
  f.ReadPixels(0, 0, tile_size.width, tile_size.height, GL_BGR, GL_UNSIGNED_BYTE, out.colour.data);
  f.ReadBuffer(GL_COLOR_ATTACHMENT1);
  f.ReadPixels(0, 0, tile_size.width, tile_size.height, GL_RED, GL_FLOAT, out.value.data);
  ThrowOnGlError(f, "rendering a wall tile");
  return out;
}

}  // namespace flue::render
