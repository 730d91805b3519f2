#include "import/png_encoder.h"

#include <bit>
#include <csetjmp>
#include <string>

#include <png.h>
#include <zlib.h>

#include "io/error.h"

namespace flue::import {

namespace {

void Append(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

void Flush(png_structp) {}

// Everything libpng may longjmp out of; no locals of the caller live across it.
void WritePng(png_structp png, png_infop info, const cv::Mat& pixels, int level) {
  const int depth = pixels.depth() == CV_16U ? 16 : 8;
  const int channels = pixels.channels();
  png_set_IHDR(png, info, static_cast<png_uint_32>(pixels.cols),
               static_cast<png_uint_32>(pixels.rows), depth,
               channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // Level 0 stores the rows (deflate's stored blocks): a filter would only cost time.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, level == 0 ? PNG_FILTER_NONE : PNG_FILTER_SUB);
  png_set_compression_level(png, level);
  png_set_compression_strategy(png, level == 0 ? Z_DEFAULT_STRATEGY : Z_RLE);
  png_write_info(png, info);
  if (channels == 3) png_set_bgr(png);  // OpenCV's order
  if (depth == 16 && std::endian::native == std::endian::little) png_set_swap(png);
  for (int r = 0; r < pixels.rows; ++r)
    png_write_row(png, const_cast<png_bytep>(pixels.ptr<png_byte>(r)));
  png_write_end(png, nullptr);
}

}  // namespace

std::vector<std::uint8_t> EncodePng(const cv::Mat& pixels, int level) {
  if ((pixels.depth() != CV_8U && pixels.depth() != CV_16U) ||
      (pixels.channels() != 1 && pixels.channels() != 3))
    throw IoError("PNG encoder: unsupported pixel type " + std::to_string(pixels.type()));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw IoError("PNG encoder: out of memory");
  }
  std::vector<std::uint8_t> out;
  // Stored (level 0) is the raw rows plus a filter byte each and block headers.
  const std::size_t raw = pixels.total() * pixels.elemSize();
  out.reserve(level == 0 ? raw + raw / 16000 * 5 + static_cast<std::size_t>(pixels.rows) + 4096
                         : raw / 2);
  png_set_write_fn(png, &out, Append, Flush);
  if (setjmp(png_jmpbuf(png))) {  // libpng reports errors by longjmp
    png_destroy_write_struct(&png, &info);
    throw IoError("PNG encoder: libpng failed");
  }
  WritePng(png, info, pixels, level);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace flue::import
