#include "io/deep_zoom.h"

#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/text_table.h"

namespace flue::io {

std::string DeepZoomOptions::Check() const {
  if (tile_px < 16 || tile_px > 4096) return "Deep Zoom tile size must be 16-4096";
  if (overlap < 0 || overlap > tile_px / 4)
    return "Deep Zoom overlap must be 0 to a quarter of a tile";
  if (format != "jpg" && format != "png") return "Deep Zoom format must be jpg or png";
  return {};
}

DeepZoomSummary WriteDeepZoom(const std::string& base, const cv::Mat& image,
                              const DeepZoomOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw InputError("Deep Zoom takes an 8-bit grey or colour image");
  }
  namespace fs = std::filesystem;
  const fs::path files = base + "_files";
  const int max_level = static_cast<int>(std::ceil(std::log2(std::max(image.cols, image.rows))));
  const std::vector<int> params = o.format == "jpg"
                                      ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality}
                                      : std::vector<int>{};
  DeepZoomSummary summary;
  cv::Mat level = image;
  for (int l = max_level; l >= 0; --l) {
    const fs::path dir = files / std::to_string(l);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw IoError(dir.string() + ": cannot create: " + ec.message());
    for (int row = 0; row * o.tile_px < level.rows; ++row) {
      for (int col = 0; col * o.tile_px < level.cols; ++col) {
        // A tile reaches `overlap` pixels into each neighbour that exists.
        const int x0 = std::max(0, col * o.tile_px - o.overlap),
                  y0 = std::max(0, row * o.tile_px - o.overlap);
        const int x1 = std::min(level.cols, (col + 1) * o.tile_px + o.overlap);
        const int y1 = std::min(level.rows, (row + 1) * o.tile_px + o.overlap);
        const std::string path =
            (dir / (std::to_string(col) + "_" + std::to_string(row) + "." + o.format)).string();
        if (!cv::imwrite(path, level(cv::Rect(x0, y0, x1 - x0, y1 - y0)), params)) {
          throw IoError(path + ": cannot write");
        }
        ++summary.tiles;
      }
    }
    ++summary.levels;
    if (l > 0) {
      cv::Mat next;
      cv::resize(level, next, cv::Size((level.cols + 1) / 2, (level.rows + 1) / 2), 0, 0,
                 cv::INTER_AREA);
      level = next;
    }
  }
  std::ofstream out = OpenForWriting(base + ".dzi");
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<Image xmlns=\"http://schemas.microsoft.com/deepzoom/2008\" Format=\"" << o.format
      << "\" Overlap=\"" << o.overlap << "\" TileSize=\"" << o.tile_px << "\">\n"
      << "  <Size Width=\"" << image.cols << "\" Height=\"" << image.rows << "\"/>\n</Image>\n";
  CloseChecked(out, base + ".dzi");
  return summary;
}

}  // namespace flue::io
