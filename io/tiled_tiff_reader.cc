#include "io/tiled_tiff_reader.h"

#include <cstdint>

#include <opencv2/imgproc.hpp>
#include <cstdarg>

#include <tiffio.h>

#include "io/error.h"

namespace flue::io {
namespace {

TIFF* Handle(void* tif) { return static_cast<TIFF*>(tif); }

// libtiff's warnings (GDAL's nodata tag 42113, which flue writes, is unknown to
// it) are not the reader's to print: a library never writes to the terminal.
int IgnoreWarning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

TIFF* OpenQuietly(const std::string& path) {
  TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetWarningHandlerExtR(options, IgnoreWarning, nullptr);
  // "m": read, not map: a wall of gigabytes mapped would count in the resident size.
  TIFF* tif = TIFFOpenExt(path.c_str(), "rm", options);
  TIFFOpenOptionsFree(options);
  return tif;
}

}  // namespace

TiledTiffReader::TiledTiffReader(const std::string& path) : path_(path) {
  TIFF* tif = OpenQuietly(path);
  if (tif == nullptr) throw InputError(path + ": cannot open as a TIFF");
  tif_ = tif;
  if (!TIFFIsTiled(tif)) {
    TIFFClose(tif);
    throw InputError(path + ": not a tiled TIFF");
  }
  uint16_t bits = 0, samples = 0, format = SAMPLEFORMAT_UINT;
  uint32_t tw = 0, th = 0;
  TIFFGetField(tif, TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetField(tif, TIFFTAG_SAMPLESPERPIXEL, &samples);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tw);
  TIFFGetField(tif, TIFFTAG_TILELENGTH, &th);
  tile_ = cv::Size(static_cast<int>(tw), static_cast<int>(th));
  if (bits == 8 && format == SAMPLEFORMAT_UINT && (samples == 1 || samples == 3)) {
    type_ = samples == 1 ? CV_8UC1 : CV_8UC3;
  } else if (bits == 32 && format == SAMPLEFORMAT_IEEEFP && samples == 1) {
    type_ = CV_32FC1;
  } else {
    TIFFClose(tif);
    throw InputError(path + ": unsupported samples (flue reads 8-bit grey or RGB and float32)");
  }
  char* description = nullptr;
  if (TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &description) && description != nullptr)
    description_ = description;
  do {
    uint32_t w = 0, h = 0;
    TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w);
    TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h);
    sizes_.emplace_back(static_cast<int>(w), static_cast<int>(h));
  } while (TIFFReadDirectory(tif));
}

TiledTiffReader::~TiledTiffReader() { TIFFClose(Handle(tif_)); }

cv::Mat TiledTiffReader::ReadTile(int level, int tx, int ty) {
  if (level < 0 || level >= levels())
    throw InputError(path_ + ": no level " + std::to_string(level));
  const cv::Size size = LevelSize(level);
  const cv::Rect rect =
      cv::Rect(tx * tile_.width, ty * tile_.height, tile_.width, tile_.height) & cv::Rect({}, size);
  if (tx < 0 || ty < 0 || rect.empty()) throw InputError(path_ + ": tile outside the level");
  TIFF* tif = Handle(tif_);
  if (!TIFFSetDirectory(tif, static_cast<tdir_t>(level)))
    throw IoError(path_ + ": cannot read level " + std::to_string(level));
  cv::Mat tile(tile_, type_);
  if (TIFFReadTile(tif, tile.data, static_cast<uint32_t>(rect.x), static_cast<uint32_t>(rect.y), 0,
                   0) < 0)
    throw IoError(path_ + ": cannot decode tile " + std::to_string(tx) + "," + std::to_string(ty) +
                  " of level " + std::to_string(level));
  if (type_ == CV_8UC3) cv::cvtColor(tile, tile, cv::COLOR_RGB2BGR);
  return tile(cv::Rect(0, 0, rect.width, rect.height)).clone();
}

cv::Mat TiledTiffReader::ReadRegion(int level, const cv::Rect& region) {
  if (level < 0 || level >= levels())
    throw InputError(path_ + ": no level " + std::to_string(level));
  if ((region & cv::Rect({}, LevelSize(level))) != region || region.empty())
    throw InputError(path_ + ": region outside the level");
  cv::Mat out(region.size(), type_);
  for (int ty = region.y / tile_.height; ty <= (region.br().y - 1) / tile_.height; ++ty)
    for (int tx = region.x / tile_.width; tx <= (region.br().x - 1) / tile_.width; ++tx) {
      const cv::Mat tile = ReadTile(level, tx, ty);
      const cv::Rect rect(tx * tile_.width, ty * tile_.height, tile.cols, tile.rows);
      const cv::Rect overlap = rect & region;
      tile(overlap - rect.tl()).copyTo(out(overlap - region.tl()));
    }
  return out;
}

}  // namespace flue::io
