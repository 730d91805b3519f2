#pragma once

// Deep Zoom (DZI) pyramid for browser viewers (OpenSeadragon): NAME.dzi (XML)
// and NAME_files/LEVEL/COL_ROW.jpg|png, level L being the image scaled by
// 2^(L - max) with max = ceil(log2(max(width, height))), tiles of tile_px with
// `overlap` pixels shared with each neighbour.

#include <functional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "io/progress.h"

namespace flue::io {

struct DeepZoomOptions {
  int tile_px = 254;
  int overlap = 1;
  std::string format = "jpg";  // or "png"
  int jpeg_quality = 90;
  ProgressCallback progress;  // stage "deep zoom", over the full-resolution tiles

  std::string Check() const;
};

struct DeepZoomSummary {
  int levels = 0;
  std::size_t tiles = 0;
};

// The pyramid's geometry, shared by the writer and the viewers that read it:
// the full-resolution level's number, and the pixels of tile (col, row) in a
// level of `level_size`, reaching `overlap` pixels into each neighbour that exists.
int DeepZoomMaxLevel(const cv::Size& size);
cv::Rect DeepZoomTileRect(int col, int row, const cv::Size& level_size, int tile_px, int overlap);

// Hands over the pixels of `region` (inside the image) as an 8-bit grey or BGR
// image of the region's size.
using RegionSource = std::function<cv::Mat(const cv::Rect& region)>;

// Streams the full-resolution level from `source`, row of tiles by row, so it
// never sits in memory whole; the next level (a quarter of the pixels) is
// accumulated meanwhile and the rest built from it. `type`: CV_8UC1 or CV_8UC3.
// Writes `base`.dzi and `base`_files/. Throws flue::InputError for bad options
// or sizes, flue::IoError when writing fails, flue::Cancelled from progress.
DeepZoomSummary WriteDeepZoom(const std::string& base, const cv::Size& size, int type,
                              const RegionSource& source, const DeepZoomOptions& options = {});

// The same from an image in memory.
DeepZoomSummary WriteDeepZoom(const std::string& base, const cv::Mat& image,
                              const DeepZoomOptions& options = {});

// A Deep Zoom image (.dzi) as flue and other tools write it.
struct DeepZoomInfo {
  std::string files_dir;  // NAME_files
  std::string format = "jpg";
  int tile_px = 254, overlap = 1;
  int width = 0, height = 0;
  int max_level = 0;  // ceil(log2(max(width, height)))

  Eigen::Vector2i LevelSize(int level) const;
  double LevelScale(int level) const;  // level pixels per full-resolution pixel
  std::string TilePath(int level, int col, int row) const;
};

// flue::InputError naming the file when it is missing or lacks the Image's
// Format, TileSize, Overlap or Size.
DeepZoomInfo ReadDeepZoomInfo(const std::string& dzi_path);

}  // namespace flue::io
