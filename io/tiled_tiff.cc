#include "io/tiled_tiff.h"

#include <memory>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <tiffio.h>

#include "io/error.h"

namespace flue::io {

std::string TiledTiffOptions::Check() const {
  if (tile_px < 16 || tile_px > 4096 || tile_px % 16 != 0)
    return "tile size must be a multiple of 16, 16-4096";
  if (jpeg_quality < 1 || jpeg_quality > 100) return "JPEG quality must be 1-100";
  return {};
}

namespace {

struct TiffCloser {
  void operator()(TIFF* t) const { TIFFClose(t); }
};

// GDAL's no-data tag (ASCII), so GDAL and QGIS treat NaN in a float layer as
// "no wall" rather than as a value.
constexpr ttag_t kGdalNoData = 42113;

void RegisterGdalNoData(TIFF* tif) {
  static const TIFFFieldInfo kInfo[] = {
      {kGdalNoData, -1, -1, TIFF_ASCII, FIELD_CUSTOM, 1, 0, const_cast<char*>("GDAL_NODATA")}};
  TIFFMergeFieldInfo(tif, kInfo, 1);
}

void SetDirectory(TIFF* tif, int width, int height, int type, bool reduced,
                  const TiledTiffOptions& o) {
  const int channels = CV_MAT_CN(type);
  const bool is_float = CV_MAT_DEPTH(type) == CV_32F;
  TIFFSetField(tif, TIFFTAG_SUBFILETYPE, reduced ? FILETYPE_REDUCEDIMAGE : 0);
  TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, static_cast<uint32_t>(width));
  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, static_cast<uint32_t>(height));
  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, static_cast<uint16_t>(channels));
  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, static_cast<uint16_t>(is_float ? 32 : 8));
  TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, is_float ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT);
  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, channels == 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
  TIFFSetField(tif, TIFFTAG_TILEWIDTH, static_cast<uint32_t>(o.tile_px));
  TIFFSetField(tif, TIFFTAG_TILELENGTH, static_cast<uint32_t>(o.tile_px));
  const bool jpeg = o.compression == TiffCompression::kJpeg && !is_float;
  TIFFSetField(tif, TIFFTAG_COMPRESSION,
               jpeg                                      ? COMPRESSION_JPEG
               : o.compression == TiffCompression::kNone ? COMPRESSION_NONE
                                                         : COMPRESSION_ADOBE_DEFLATE);
  if (jpeg) TIFFSetField(tif, TIFFTAG_JPEGQUALITY, o.jpeg_quality);
  if (!o.description.empty() && !reduced)
    TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, o.description.c_str());
  if (is_float) {
    RegisterGdalNoData(tif);  // per directory: libtiff forgets custom fields between them
    TIFFSetField(tif, kGdalNoData, "nan");
  }
}

// Writes one tile: pads edge tiles, turns BGR into RGB.
void PutTile(TIFF* tif, const std::string& path, const cv::Mat& tile, int x, int y, int tile_px,
             int type) {
  cv::Mat padded(tile_px, tile_px, type, cv::Scalar::all(0));
  const cv::Rect inside(0, 0, std::min(tile.cols, tile_px), std::min(tile.rows, tile_px));
  tile(inside).copyTo(padded(inside));
  if (CV_MAT_CN(type) == 3) cv::cvtColor(padded, padded, cv::COLOR_BGR2RGB);
  if (TIFFWriteTile(tif, padded.data, static_cast<uint32_t>(x), static_cast<uint32_t>(y), 0, 0) <
      0) {
    throw IoError(path + ": writing a tile failed (disk full?)");
  }
}

}  // namespace

TiledTiffSummary WriteTiledTiff(const std::string& path, int width, int height, int type,
                                const TileSource& source, const TiledTiffOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (width <= 0 || height <= 0) throw InputError("image size must be positive");
  if (type != CV_8UC1 && type != CV_8UC3 && type != CV_32FC1) {
    throw InputError("tiled TIFF takes 8-bit grey, 8-bit colour or float images");
  }
  std::unique_ptr<TIFF, TiffCloser> tif(TIFFOpen(path.c_str(), "w8"));  // "8": BigTIFF
  if (!tif) throw IoError(path + ": cannot open for writing");
  const int t = o.tile_px;
  const int cols = (width + t - 1) / t, rows = (height + t - 1) / t;
  TiledTiffSummary summary;
  // Level 0 streamed; level 1 gathered at half size for the overviews.
  cv::Mat half;
  const bool pyramid = o.overviews && (width > t || height > t);
  if (pyramid) half.create((height + 1) / 2, (width + 1) / 2, type);
  SetDirectory(tif.get(), width, height, type, false, o);
  for (int ty = 0; ty < rows; ++ty) {
    for (int tx = 0; tx < cols; ++tx) {
      const cv::Mat tile = source(tx, ty);
      const int w = std::min(t, width - tx * t), h = std::min(t, height - ty * t);
      if (tile.type() != type || tile.cols < w || tile.rows < h) {
        throw InputError("tile (" + std::to_string(tx) + ", " + std::to_string(ty) +
                         ") has the wrong size or type");
      }
      PutTile(tif.get(), path, tile, tx * t, ty * t, t, type);
      ++summary.tiles;
      if (pyramid) {
        cv::Mat small;
        cv::resize(tile(cv::Rect(0, 0, w, h)), small, cv::Size((w + 1) / 2, (h + 1) / 2), 0, 0,
                   cv::INTER_AREA);
        small.copyTo(half(cv::Rect(tx * t / 2, ty * t / 2, small.cols, small.rows)));
      }
      ReportProgress(o.progress, {"tiles", summary.tiles, static_cast<std::size_t>(rows * cols)});
    }
  }
  if (!TIFFWriteDirectory(tif.get())) throw IoError(path + ": cannot write the directory");
  summary.levels = 1;
  for (cv::Mat level = half; pyramid && !level.empty();) {
    SetDirectory(tif.get(), level.cols, level.rows, type, true, o);
    for (int y = 0; y < level.rows; y += t) {
      for (int x = 0; x < level.cols; x += t) {
        const cv::Rect r(x, y, std::min(t, level.cols - x), std::min(t, level.rows - y));
        PutTile(tif.get(), path, level(r), x, y, t, type);
        ++summary.tiles;
      }
    }
    if (!TIFFWriteDirectory(tif.get()))
      throw IoError(path + ": cannot write an overview directory");
    ++summary.levels;
    if (level.cols <= t && level.rows <= t) break;
    cv::Mat next;
    cv::resize(level, next, cv::Size((level.cols + 1) / 2, (level.rows + 1) / 2), 0, 0,
               cv::INTER_AREA);
    level = next;
  }
  return summary;
}

}  // namespace flue::io
