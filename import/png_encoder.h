#pragma once

// PNG encoding for imported frames through libpng with one fixed row filter
// (Sub) instead of libpng's adaptive choice: OpenCV 4.6's imencode cannot set
// the filter, and the adaptive heuristic (trying all five filters on every row)
// took 41 % of an import's time. Lossless like any PNG.

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace flue::import {

// 8-bit grey, 8-bit BGR or 16-bit grey (host byte order) pixels to PNG bytes;
// zlib level 0..9 with the Z_RLE strategy. flue::IoError when libpng fails.
std::vector<std::uint8_t> EncodePng(const cv::Mat& pixels, int level);

}  // namespace flue::import
