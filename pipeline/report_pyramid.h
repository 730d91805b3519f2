#pragma once

// The parts of a wall's Deep Zoom pyramid that a report carries: its coarser
// levels copied as they are (a DZI cut at level L is the same files as the
// levels 0..L of the full one, the image being level L's size), and regions
// of a level assembled from its tiles for the report's still images.

#include <cstddef>
#include <string>

#include <opencv2/core/mat.hpp>

#include "io/deep_zoom.h"
#include "io/progress.h"

namespace flue::pipeline {

// The finest level of `info` whose scale is no finer than `max_zoom_mm_per_px`,
// full-resolution pixels being `mm_per_px`.
int CarriedLevel(const io::DeepZoomInfo& info, double mm_per_px, double max_zoom_mm_per_px);

// Copies levels 0..`level` of `info` to `base`_files/ and writes `base`.dzi for
// an image of level `level`'s size. Returns the tiles copied. flue::IoError
// when a tile is missing or cannot be copied.
std::size_t CopyDeepZoomLevels(const io::DeepZoomInfo& info, int level, const std::string& base,
                               const ProgressCallback& progress);

// `region` (pixels of `level`, clipped to it) assembled from the level's tiles,
// BGR; a tile that cannot be read stays black.
cv::Mat DeepZoomRegion(const io::DeepZoomInfo& info, int level, const cv::Rect& region);

// The coarsest level at which `full_region` (full-resolution pixels) is at
// least `px` pixels on its longer side (the finest level when none is).
int LevelForPixels(const io::DeepZoomInfo& info, const cv::Rect& full_region, int px);

}  // namespace flue::pipeline
