#include "pipeline/report_pyramid.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "io/error.h"

namespace flue::pipeline {
namespace fs = std::filesystem;

int CarriedLevel(const io::DeepZoomInfo& info, double mm_per_px, double max_zoom_mm_per_px) {
  if (!(max_zoom_mm_per_px > mm_per_px)) return info.max_level;
  // Level max - k has 2^k times the full resolution's millimetres per pixel.
  const int k = static_cast<int>(std::ceil(std::log2(max_zoom_mm_per_px / mm_per_px) - 1e-9));
  return std::clamp(info.max_level - k, 0, info.max_level);
}

std::size_t CopyDeepZoomLevels(const io::DeepZoomInfo& info, int level, const std::string& base,
                               const ProgressCallback& progress) {
  const fs::path files = base + "_files";
  std::size_t total = 0;
  for (int l = 0; l <= level; ++l) {
    const Eigen::Vector2i s = info.LevelSize(l);
    total += static_cast<std::size_t>(((s.x() + info.tile_px - 1) / info.tile_px) *
                                      ((s.y() + info.tile_px - 1) / info.tile_px));
  }
  std::size_t done = 0;
  for (int l = 0; l <= level; ++l) {
    const Eigen::Vector2i s = info.LevelSize(l);
    const fs::path dir = files / std::to_string(l);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw IoError(dir.string() + ": cannot create (" + ec.message() + ")");
    const int cols = (s.x() + info.tile_px - 1) / info.tile_px;
    const int rows = (s.y() + info.tile_px - 1) / info.tile_px;
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const std::string from = info.TilePath(l, c, r);
        const fs::path to = dir / (std::to_string(c) + "_" + std::to_string(r) + "." + info.format);
        if (!fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec) || ec)
          throw IoError(from + ": cannot copy into the report (" +
                        (ec ? ec.message() : std::string("not copied")) +
                        "); is the wall's pyramid complete?");
      }
      done += static_cast<std::size_t>(cols);
      ReportProgress(progress, {"pyramid", done, total});
    }
  }
  const Eigen::Vector2i size = info.LevelSize(level);
  const std::string dzi = base + ".dzi";
  std::ofstream out(dzi);
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<Image xmlns=\"http://schemas.microsoft.com/deepzoom/2008\" Format=\"" << info.format
      << "\" Overlap=\"" << info.overlap << "\" TileSize=\"" << info.tile_px << "\">\n"
      << "  <Size Width=\"" << size.x() << "\" Height=\"" << size.y() << "\"/>\n</Image>\n";
  if (!out.flush()) throw IoError(dzi + ": cannot write");
  return done;
}

cv::Mat DeepZoomRegion(const io::DeepZoomInfo& info, int level, const cv::Rect& region) {
  const Eigen::Vector2i s = info.LevelSize(level);
  const cv::Size level_size(s.x(), s.y());
  const cv::Rect want = region & cv::Rect(0, 0, s.x(), s.y());
  cv::Mat out(std::max(want.height, 1), std::max(want.width, 1), CV_8UC3, cv::Scalar::all(0));
  if (want.empty()) return out;
  const int t = info.tile_px;
  for (int r = want.y / t; r <= (want.br().y - 1) / t; ++r) {
    for (int c = want.x / t; c <= (want.br().x - 1) / t; ++c) {
      const cv::Mat tile = cv::imread(info.TilePath(level, c, r), cv::IMREAD_COLOR);
      if (tile.empty()) continue;
      // The tile's own pixels (without the overlap) that the region wants.
      const cv::Rect with_overlap = io::DeepZoomTileRect(c, r, level_size, t, info.overlap);
      const cv::Rect core = cv::Rect(c * t, r * t, t, t) & want;
      const cv::Rect in_tile = (core - with_overlap.tl()) & cv::Rect(0, 0, tile.cols, tile.rows);
      if (in_tile.size() != core.size()) continue;  // not the size the .dzi says
      tile(in_tile).copyTo(out(core - want.tl()));
    }
  }
  return out;
}

int LevelForPixels(const io::DeepZoomInfo& info, const cv::Rect& full_region, int px) {
  const double longest = std::max(full_region.width, full_region.height);
  for (int l = 0; l <= info.max_level; ++l)
    if (longest * info.LevelScale(l) >= px) return l;
  return info.max_level;
}

}  // namespace flue::pipeline
