#pragma once

// Deep Zoom (DZI) pyramid for browser viewers (OpenSeadragon): NAME.dzi (XML)
// and NAME_files/LEVEL/COL_ROW.jpg|png, level L being the image scaled by
// 2^(L - max) with max = ceil(log2(max(width, height))), tiles of tile_px with
// `overlap` pixels shared with each neighbour.

#include <string>

#include <opencv2/core/mat.hpp>

namespace flue::io {

struct DeepZoomOptions {
  int tile_px = 254;
  int overlap = 1;
  std::string format = "jpg";  // or "png"
  int jpeg_quality = 90;

  std::string Check() const;
};

struct DeepZoomSummary {
  int levels = 0;
  std::size_t tiles = 0;
};

// `image`: 8-bit grey or BGR. Writes `base`.dzi and `base`_files/. Throws
// flue::InputError for bad options, flue::IoError when writing fails.
DeepZoomSummary WriteDeepZoom(const std::string& base, const cv::Mat& image,
                              const DeepZoomOptions& options = {});

}  // namespace flue::io
