#include "import/ros_image.h"

#include <bit>
#include <cstring>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"

namespace flue::import {

namespace {

struct EncodingInfo {
  int type;        // the Mat type of the raw data
  int conversion;  // to what flue writes; -1 none
};

// ROS names a Bayer pattern by its first row's first two pixels; OpenCV by the
// second row's second and third, so bayer_rggb8 is OpenCV's BayerBG (as in cv_bridge).
const std::map<std::string, EncodingInfo>& Encodings() {
  static const std::map<std::string, EncodingInfo> table = {
      {"mono8", {CV_8UC1, -1}},
      {"8UC1", {CV_8UC1, -1}},
      {"mono16", {CV_16UC1, -1}},
      {"16UC1", {CV_16UC1, -1}},
      {"bgr8", {CV_8UC3, -1}},
      {"8UC3", {CV_8UC3, -1}},
      {"rgb8", {CV_8UC3, cv::COLOR_RGB2BGR}},
      {"bayer_rggb8", {CV_8UC1, cv::COLOR_BayerBG2BGR}},
      {"bayer_bggr8", {CV_8UC1, cv::COLOR_BayerRG2BGR}},
      {"bayer_gbrg8", {CV_8UC1, cv::COLOR_BayerGR2BGR}},
      {"bayer_grbg8", {CV_8UC1, cv::COLOR_BayerGB2BGR}},
  };
  return table;
}

}  // namespace

cv::Mat ImageToMat(const RosImage& image) {
  const auto it = Encodings().find(image.encoding);
  if (it == Encodings().end())
    throw InputError("image encoding '" + image.encoding +
                     "' is not one flue imports (mono8, mono16, rgb8, bgr8, bayer_rggb8, "
                     "bayer_bggr8, bayer_gbrg8, bayer_grbg8)");
  const int type = it->second.type;
  const std::uint64_t row_bytes = std::uint64_t{image.width} * CV_ELEM_SIZE(type);
  if (image.width == 0 || image.height == 0)
    throw InputError("image of " + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + " px is empty");
  if (image.step < row_bytes)
    throw InputError("image step " + std::to_string(image.step) + " is less than " +
                     std::to_string(row_bytes) + " bytes, a row of " + std::to_string(image.width) +
                     " px of " + image.encoding);
  if (std::uint64_t{image.step} * image.height != image.data.size())
    throw InputError("image data of " + std::to_string(image.data.size()) + " bytes is not " +
                     std::to_string(image.height) + " rows of step " + std::to_string(image.step) +
                     " (" + std::to_string(image.width) + "x" + std::to_string(image.height) + " " +
                     image.encoding + ")");
  const cv::Mat raw(static_cast<int>(image.height), static_cast<int>(image.width), type,
                    const_cast<std::uint8_t*>(image.data.data()), image.step);
  cv::Mat out;
  if (it->second.conversion >= 0) {
    cv::cvtColor(raw, out, it->second.conversion);
  } else {
    out = raw.clone();
  }
  const bool host_big = std::endian::native == std::endian::big;
  if (CV_ELEM_SIZE1(type) == 2 && (image.is_bigendian != 0) != host_big) {
    for (int r = 0; r < out.rows; ++r) {
      auto* p = out.ptr<std::uint16_t>(r);
      for (int c = 0; c < out.cols; ++c)
        p[c] = static_cast<std::uint16_t>((p[c] << 8) | (p[c] >> 8));
    }
  }
  return out;
}

std::vector<std::uint8_t> CompressedToPng(const RosCompressedImage& image, int png_level) {
  static constexpr std::uint8_t kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const bool is_png = image.data.size() >= 8 && std::memcmp(image.data.data(), kPng, 8) == 0;
  const bool says_png = image.format.find("png") != std::string::npos;
  const bool says_jpeg = image.format.find("jpeg") != std::string::npos ||
                         image.format.find("jpg") != std::string::npos;
  if (says_png && is_png) return {image.data.begin(), image.data.end()};
  if (!says_jpeg && !says_png)
    throw InputError("compressed image format '" + image.format +
                     "' is not one flue imports (jpeg, png)");
  const cv::Mat buffer(1, static_cast<int>(image.data.size()), CV_8UC1,
                       const_cast<std::uint8_t*>(image.data.data()));
  const cv::Mat pixels = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  if (pixels.empty())
    throw InputError("compressed image of " + std::to_string(image.data.size()) +
                     " bytes does not decode as " + image.format);
  std::vector<std::uint8_t> png;
  cv::imencode(".png", pixels, png, {cv::IMWRITE_PNG_COMPRESSION, png_level});
  return png;
}

}  // namespace flue::import
