#pragma once

// Pyramidal tiled BigTIFF, the wall image's format (GDAL, libvips and QGIS open
// it): full resolution in the first directory, then overviews halving each time
// (SUBFILETYPE = reduced image) down to one tile. Level 0 is written tile by
// tile as the source hands it over, so it never sits in memory whole; the
// overviews, a quarter of the size and less, are built in memory meanwhile.

#include <functional>
#include <string>

#include <opencv2/core/mat.hpp>

#include "io/progress.h"

namespace flue::io {

enum class TiffCompression { kDeflate, kJpeg, kNone };

struct TiledTiffOptions {
  int tile_px = 256;  // multiple of 16
  TiffCompression compression = TiffCompression::kDeflate;
  int jpeg_quality = 90;  // 8-bit images only
  bool overviews = true;
  std::string description;    // ImageDescription (scale, theta origin, heights)
  ProgressCallback progress;  // stage "tiles"

  std::string Check() const;
};

// Hands over the full-resolution tile at tile column tx, row ty: tile_px square
// (edge tiles may be smaller; they are padded), CV_8UC1, CV_8UC3 (BGR) or CV_32FC1.
using TileSource = std::function<cv::Mat(int tx, int ty)>;

struct TiledTiffSummary {
  int levels = 0;
  std::size_t tiles = 0;
};

// Throws flue::IoError when writing fails, flue::InputError for bad sizes/types.
TiledTiffSummary WriteTiledTiff(const std::string& path, int width, int height, int type,
                                const TileSource& source, const TiledTiffOptions& options);

}  // namespace flue::io
