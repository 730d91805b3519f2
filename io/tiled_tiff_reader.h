#pragma once

// Reads the pyramidal tiled TIFFs that WriteTiledTiff writes (and other tiled
// 8-bit or float32 TIFFs, one or three samples per pixel): a level's size, one
// tile, or a region assembled from tiles, so a viewer never loads a level whole.

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace flue::io {

class TiledTiffReader {
 public:
  // Throws flue::InputError naming the file for a missing, untiled or
  // unsupported TIFF (a sample type other than 8-bit unsigned or 32-bit float).
  explicit TiledTiffReader(const std::string& path);
  ~TiledTiffReader();
  TiledTiffReader(const TiledTiffReader&) = delete;
  TiledTiffReader& operator=(const TiledTiffReader&) = delete;

  int levels() const { return static_cast<int>(sizes_.size()); }
  cv::Size LevelSize(int level) const { return sizes_.at(static_cast<std::size_t>(level)); }
  cv::Size tile_size() const { return tile_; }
  int type() const { return type_; }  // CV_8UC1, CV_8UC3 (BGR) or CV_32FC1
  const std::string& description() const { return description_; }

  // Tile (tx, ty) of `level`, clipped to the level. Throws flue::InputError for
  // a tile outside the level, flue::IoError when the file cannot be decoded.
  cv::Mat ReadTile(int level, int tx, int ty);
  // `region` inside the level.
  cv::Mat ReadRegion(int level, const cv::Rect& region);

 private:
  std::string path_;
  void* tif_ = nullptr;  // TIFF*, kept out of the header
  std::vector<cv::Size> sizes_;
  cv::Size tile_;
  int type_ = 0;
  std::string description_;
};

}  // namespace flue::io
