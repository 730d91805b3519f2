#pragma once

// The unwrapped wall's triangles sorted by row of tiles into temporary files as
// the faces stream in, and read back one row at a time: `flue unwrap` holds
// the vertices' unwrapped coordinates and one or two rows of triangles, never
// the whole mesh, so meshes larger than memory go through.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "render/wall_tiles.h"

namespace flue::pipeline {

// One corner of an unwrapped triangle, as written to the row files.
struct WallCorner {
  Eigen::Vector2d uv_m{0, 0};
  float radial_m = 0;
  float value = 0;  // deviation, mm
  std::uint8_t rgb[4] = {128, 128, 128, 255};
  float tex[2] = {0, 0};  // texture coordinates (render::WallMesh::tex), when textured
};

class WallRowFiles {
 public:
  // Creates `dir` for the files; flue::IoError when it cannot.
  WallRowFiles(std::string dir, const render::WallImage& image, const render::TileGrid& grid,
               bool colour, bool textured);
  ~WallRowFiles();  // removes the files and `dir`
  WallRowFiles(const WallRowFiles&) = delete;
  WallRowFiles& operator=(const WallRowFiles&) = delete;

  // Appends the triangle to the file of every row of tiles its bounding box
  // touches (TileBins' rule); a triangle covering no pixel centre is dropped.
  void Add(const WallCorner (&corners)[3]);
  // Flushes the files; flue::IoError when writing failed (a full disk).
  void Finish();
  // Row `row`'s triangles as an unindexed mesh (three vertices per face).
  render::WallMesh Row(int row) const;
  std::size_t entries() const { return entries_; }  // triangle-row pairs written

 private:
  std::string Path(int row) const;
  std::string dir_;
  render::WallImage image_;
  render::TileGrid grid_;
  bool colour_, textured_;
  std::vector<std::FILE*> files_;
  std::size_t entries_ = 0;
};

}  // namespace flue::pipeline
