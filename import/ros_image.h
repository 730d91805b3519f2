#pragma once

// sensor_msgs Image and CompressedImage to pixels flue writes as PNG.

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "import/ros_messages.h"

namespace flue::import {

// The image's pixels as OpenCV holds them: mono8 CV_8UC1, mono16 CV_16UC1 (in
// host byte order), rgb8 and bgr8 CV_8UC3 BGR, bayer_rggb8/bggr8/gbrg8/grbg8
// debayered to CV_8UC3 BGR (OpenCV's bilinear demosaicing). Copies the pixels.
// Throws flue::InputError for an unknown encoding, or when step, width, height
// and the data's size disagree.
cv::Mat ImageToMat(const RosImage& image);

// PNG bytes of a CompressedImage: "png" data as it is (already lossless), "jpeg"
// decoded and re-encoded. flue::InputError for another format or bad data.
std::vector<std::uint8_t> CompressedToPng(const RosCompressedImage& image, int png_level);

}  // namespace flue::import
