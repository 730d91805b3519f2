#pragma once

// The unwrapped wall as the tile renderers take it, the pixel grid laid over it,
// the binning of triangles by tile, and the CPU reference rasteriser that the
// GL renderer is tested against.
//
// Pixel grid: column x covers u in [u_min + x s, u_min + (x + 1) s), row y covers
// v in (v_max - (y + 1) s, v_max - y s] (up is up, as on the wall), s = mm_per_px
// / 1000; a pixel takes the surface at its centre, no antialiasing, so a
// pixel's value is the mesh's value there. Where surfaces overlap (a ladder
// before the wall) the one nearest the axis wins, as a camera inside sees it.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace flue::render {

struct WallMesh {
  std::vector<Eigen::Vector2d> uv_m;  // per vertex: arc length, height
  std::vector<float> radial_m;        // per vertex, + away from the axis (the depth order)
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> rgb;  // per vertex, or empty: grey 128
  std::vector<float> value;                            // per vertex (deviation mm), or empty: NaN
  // Per vertex, or empty: where the colour comes from in a texture (x right,
  // y down, 0..1 across the image; GL's convention for an image uploaded top
  // row first), instead of rgb.
  std::vector<Eigen::Vector2f> tex;
  std::vector<Eigen::Vector3i> faces;
  // Empty when consistent, else what is wrong.
  std::string Check() const;
};

struct WallImage {
  double mm_per_px = 1;
  double u_min_m = 0;  // left edge of column 0
  double v_max_m = 0;  // top edge of row 0
  int width_px = 0, height_px = 0;
  // Continuous pixel coordinates (x right, y down; the centre of pixel (0, 0) is (0.5, 0.5)).
  Eigen::Vector2d PixelFromUv(const Eigen::Vector2d& uv_m) const;
  Eigen::Vector2d UvFromPixel(const Eigen::Vector2d& pixel) const;
};

// Covers u in [0, width_m) and v in [v_min_m, v_max_m] at `mm_per_px`, with
// every pixel centre inside (so up to half a pixel of each edge may be left out).
WallImage FitWallImage(double width_m, double v_min_m, double v_max_m, double mm_per_px);

struct TileGrid {
  int tile_width_px = 800, tile_height_px = 600;
  int image_width_px = 0, image_height_px = 0;
  int columns() const { return (image_width_px + tile_width_px - 1) / tile_width_px; }
  int rows() const { return (image_height_px + tile_height_px - 1) / tile_height_px; }
  // The tile's pixels, clipped to the image (edge tiles are smaller).
  cv::Rect TileRect(int column, int row) const;
};

// The pixels whose centres lie in the bounding box of the `n` points (u, v in
// metres), clipped to the image: what a triangle may cover. False when none.
bool CoveredPixels(const WallImage& image, const Eigen::Vector2d* uv_m, int n, cv::Rect* pixels);

// Each tile's faces: those whose bounding box touches the tile (CoveredPixels).
class TileBins {
 public:
  TileBins(const WallMesh& mesh, const WallImage& image, const TileGrid& grid);
  const std::vector<std::uint32_t>& Faces(int column, int row) const;
  std::size_t entries() const { return entries_; }  // face-tile pairs

 private:
  TileGrid grid_;
  std::vector<std::vector<std::uint32_t>> bins_;
  std::size_t entries_ = 0;
};

// What both renderers draw: one tile's triangles as unindexed vertices in
// tile pixels, so GL and the CPU see the same float inputs.
struct TileVertex {
  float x = 0, y = 0;  // tile pixels
  float depth = 0;     // [0, 1], 0 nearest the axis
  std::uint8_t rgb[4] = {128, 128, 128, 255};
  float value = 0;
  float s = 0, t = 0;  // texture coordinates (WallMesh::tex), when a texture is bound
};
std::vector<TileVertex> TileVertices(const WallMesh& mesh, const std::vector<std::uint32_t>& faces,
                                     const WallImage& image, const cv::Rect& tile);

struct TileLayers {
  cv::Mat colour;  // CV_8UC3 BGR, black where there is no surface
  cv::Mat value;   // CV_32FC1, NaN where there is no surface
};

// The reference: pixel centres inside or on a triangle's edges, attributes
// interpolated barycentrically, depth test "less", colour rounded to 8 bits.
// With `texture` (CV_8UC3 BGR), colour is sampled from it at (s, t) as GL's
// GL_LINEAR with GL_CLAMP_TO_EDGE does: bilinear between texel centres.
TileLayers RasteriseTileCpu(const std::vector<TileVertex>& vertices, const cv::Size& tile_size,
                            const cv::Mat* texture = nullptr);

}  // namespace flue::render
