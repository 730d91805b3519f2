#pragma once

// Renders wall tiles with GLSL (shaders/unwrap_tile.*) into an offscreen
// framebuffer: colour (RGBA8) and the value layer (R32F) as two targets of one
// pass with a 32-bit float depth test. Each call uploads only that tile's
// triangles, so the whole mesh never goes to the GPU at once.

#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "render/gl_context.h"
#include "render/wall_tiles.h"

namespace flue::render {

class GlTileRenderer {
 public:
  // `context` must outlive the renderer. Throws flue::Error when the driver
  // cannot give a `max_tile` framebuffer (OSMesa: at most 16384 px a side).
  GlTileRenderer(GlContext& context, const cv::Size& max_tile);
  ~GlTileRenderer();
  GlTileRenderer(const GlTileRenderer&) = delete;
  GlTileRenderer& operator=(const GlTileRenderer&) = delete;

  // Colour from `texture` (CV_8UC3 BGR) at each vertex's (s, t) from now on,
  // linear filtering, clamped at the edges; an empty Mat goes back to vertex
  // colour. Throws flue::InputError for a texture larger than GL allows.
  void SetTexture(const cv::Mat& texture);
  // `tile_size` at most `max_tile`. Throws flue::Error on a GL error.
  TileLayers Render(const std::vector<TileVertex>& vertices, const cv::Size& tile_size);

 private:
  struct Gl;
  std::unique_ptr<Gl> gl_;
};

}  // namespace flue::render
