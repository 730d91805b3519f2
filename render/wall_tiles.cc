#include "render/wall_tiles.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/error.h"

namespace flue::render {
namespace {

// Radial offsets map to depth around 0.5 over +-10 m: a 32-bit float depth
// then still separates surfaces a micrometre apart.
constexpr double kDepthRangeM = 10.0;

float DepthOf(float radial_m) {
  return static_cast<float>(std::clamp(0.5 + radial_m / (2 * kDepthRangeM), 0.0, 1.0));
}

// Pixel centres covered by [lo, hi] on one axis: [first, last].
void CentreRange(double lo, double hi, int* first, int* last) {
  *first = static_cast<int>(std::ceil(lo - 0.5));
  *last = static_cast<int>(std::floor(hi - 0.5));
}

}  // namespace

std::string WallMesh::Check() const {
  const std::size_t n = uv_m.size();
  if (radial_m.size() != n) return "radial offsets do not match the vertices";
  if (!rgb.empty() && rgb.size() != n) return "colours do not match the vertices";
  if (!value.empty() && value.size() != n) return "values do not match the vertices";
  if (!tex.empty() && tex.size() != n) return "texture coordinates do not match the vertices";
  for (const Eigen::Vector3i& f : faces)
    for (int k = 0; k < 3; ++k)
      if (f[k] < 0 || static_cast<std::size_t>(f[k]) >= n) return "face index out of range";
  return {};
}

Eigen::Vector2d WallImage::PixelFromUv(const Eigen::Vector2d& uv_m) const {
  const double s = mm_per_px / 1000;
  return {(uv_m.x() - u_min_m) / s, (v_max_m - uv_m.y()) / s};
}

Eigen::Vector2d WallImage::UvFromPixel(const Eigen::Vector2d& pixel) const {
  const double s = mm_per_px / 1000;
  return {u_min_m + pixel.x() * s, v_max_m - pixel.y() * s};
}

WallImage FitWallImage(double width_m, double v_min_m, double v_max_m, double mm_per_px) {
  if (!(mm_per_px > 0) || !(width_m > 0) || !(v_max_m > v_min_m))
    throw InputError("the wall image needs a positive scale, width and height");
  WallImage image;
  image.mm_per_px = mm_per_px;
  image.u_min_m = 0;
  image.v_max_m = v_max_m;
  const double s = mm_per_px / 1000;
  // Every pixel centre on the wall: the last column and row end within half a
  // pixel of the wall's edge, so the image wraps around without a gap.
  image.width_px = std::max(1, static_cast<int>(std::floor(width_m / s + 0.5)));
  image.height_px = std::max(1, static_cast<int>(std::floor((v_max_m - v_min_m) / s + 0.5)));
  return image;
}

cv::Rect TileGrid::TileRect(int column, int row) const {
  const int x = column * tile_width_px, y = row * tile_height_px;
  return {x, y, std::min(tile_width_px, image_width_px - x),
          std::min(tile_height_px, image_height_px - y)};
}

bool CoveredPixels(const WallImage& image, const Eigen::Vector2d* uv_m, int n, cv::Rect* pixels) {
  Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d p = image.PixelFromUv(uv_m[k]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  int x0, x1, y0, y1;
  CentreRange(lo.x(), hi.x(), &x0, &x1);
  CentreRange(lo.y(), hi.y(), &y0, &y1);
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, image.width_px - 1);
  y1 = std::min(y1, image.height_px - 1);
  if (x0 > x1 || y0 > y1) return false;
  *pixels = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  return true;
}

TileBins::TileBins(const WallMesh& mesh, const WallImage& image, const TileGrid& grid)
    : grid_(grid) {
  if (grid.tile_width_px <= 0 || grid.tile_height_px <= 0)
    throw InputError("tiles must be at least one pixel");
  bins_.resize(static_cast<std::size_t>(grid.columns()) * grid.rows());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector2d corners[3] = {mesh.uv_m[mesh.faces[f][0]], mesh.uv_m[mesh.faces[f][1]],
                                        mesh.uv_m[mesh.faces[f][2]]};
    cv::Rect covered;
    if (!CoveredPixels(image, corners, 3, &covered)) continue;
    const int x0 = covered.x, y0 = covered.y, x1 = covered.br().x - 1, y1 = covered.br().y - 1;
    for (int r = y0 / grid.tile_height_px; r <= y1 / grid.tile_height_px; ++r)
      for (int c = x0 / grid.tile_width_px; c <= x1 / grid.tile_width_px; ++c) {
        bins_[static_cast<std::size_t>(r) * grid.columns() + c].push_back(
            static_cast<std::uint32_t>(f));
        ++entries_;
      }
  }
}

const std::vector<std::uint32_t>& TileBins::Faces(int column, int row) const {
  return bins_.at(static_cast<std::size_t>(row) * grid_.columns() + column);
}

std::vector<TileVertex> TileVertices(const WallMesh& mesh, const std::vector<std::uint32_t>& faces,
                                     const WallImage& image, const cv::Rect& tile) {
  std::vector<TileVertex> out;
  out.reserve(3 * faces.size());
  for (const std::uint32_t f : faces)
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.faces[f][k];
      const Eigen::Vector2d p = image.PixelFromUv(mesh.uv_m[i]);
      TileVertex v;
      v.x = static_cast<float>(p.x() - tile.x);
      v.y = static_cast<float>(p.y() - tile.y);
      v.depth = DepthOf(mesh.radial_m[i]);
      if (!mesh.rgb.empty())
        for (int c = 0; c < 3; ++c) v.rgb[c] = mesh.rgb[i][c];
      v.value = mesh.value.empty() ? std::numeric_limits<float>::quiet_NaN() : mesh.value[i];
      if (!mesh.tex.empty()) {
        v.s = mesh.tex[i].x();
        v.t = mesh.tex[i].y();
      }
      out.push_back(v);
    }
  return out;
}

namespace {

// GL_LINEAR with GL_CLAMP_TO_EDGE at (s, t), BGR.
cv::Vec3d SampleLinear(const cv::Mat& texture, double s, double t) {
  const double x = s * texture.cols - 0.5, y = t * texture.rows - 0.5;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  const auto at = [&](int xi, int yi) {
    return cv::Vec3d(texture.at<cv::Vec3b>(std::clamp(yi, 0, texture.rows - 1),
                                           std::clamp(xi, 0, texture.cols - 1)));
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

}  // namespace

TileLayers RasteriseTileCpu(const std::vector<TileVertex>& vertices, const cv::Size& tile_size,
                            const cv::Mat* texture) {
  TileLayers out;
  out.colour = cv::Mat(tile_size, CV_8UC3, cv::Scalar::all(0));
  out.value = cv::Mat(tile_size, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  cv::Mat depth(tile_size, CV_32FC1, cv::Scalar(2.0f));
  for (std::size_t t = 0; t + 2 < vertices.size(); t += 3) {
    const TileVertex* v = &vertices[t];
    const double area =
        (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[2].x - v[0].x) * (v[1].y - v[0].y);
    if (area == 0) continue;
    int x0, x1, y0, y1;
    CentreRange(std::min({v[0].x, v[1].x, v[2].x}), std::max({v[0].x, v[1].x, v[2].x}), &x0, &x1);
    CentreRange(std::min({v[0].y, v[1].y, v[2].y}), std::max({v[0].y, v[1].y, v[2].y}), &y0, &y1);
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, tile_size.width - 1);
    y1 = std::min(y1, tile_size.height - 1);
    for (int y = y0; y <= y1; ++y) {
      const double py = y + 0.5;
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5;
        // Barycentric weights from edge functions, the triangle's winding either way.
        double w[3];
        for (int k = 0; k < 3; ++k) {
          const TileVertex& a = v[(k + 1) % 3];
          const TileVertex& b = v[(k + 2) % 3];
          w[k] = ((b.x - a.x) * (py - a.y) - (px - a.x) * (b.y - a.y)) / area;
        }
        if (w[0] < 0 || w[1] < 0 || w[2] < 0) continue;
        const float z =
            static_cast<float>(w[0] * v[0].depth + w[1] * v[1].depth + w[2] * v[2].depth);
        float& stored = depth.at<float>(y, x);
        if (!(z < stored)) continue;
        stored = z;
        auto& bgr = out.colour.at<cv::Vec3b>(y, x);
        if (texture != nullptr) {
          const cv::Vec3d sampled =
              SampleLinear(*texture, w[0] * v[0].s + w[1] * v[1].s + w[2] * v[2].s,
                           w[0] * v[0].t + w[1] * v[1].t + w[2] * v[2].t);
          for (int c = 0; c < 3; ++c)
            bgr[c] = static_cast<std::uint8_t>(std::clamp(std::lround(sampled[c]), 0L, 255L));
        } else {
          for (int c = 0; c < 3; ++c) {
            const double level = w[0] * v[0].rgb[c] + w[1] * v[1].rgb[c] + w[2] * v[2].rgb[c];
            bgr[2 - c] = static_cast<std::uint8_t>(std::clamp(std::lround(level), 0L, 255L));
          }
        }
        out.value.at<float>(y, x) =
            static_cast<float>(w[0] * v[0].value + w[1] * v[1].value + w[2] * v[2].value);
      }
    }
  }
  return out;
}

}  // namespace flue::render
