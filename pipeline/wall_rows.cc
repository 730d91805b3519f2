#include "pipeline/wall_rows.h"

#include <filesystem>
#include <system_error>

#include "io/error.h"

namespace flue::pipeline {

WallRowFiles::WallRowFiles(std::string dir, const render::WallImage& image,
                           const render::TileGrid& grid, bool colour, bool textured)
    : dir_(std::move(dir)), image_(image), grid_(grid), colour_(colour), textured_(textured) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw IoError(dir_ + ": cannot create: " + ec.message());
  files_.assign(static_cast<std::size_t>(grid_.rows()), nullptr);
  for (int r = 0; r < grid_.rows(); ++r) {
    std::FILE* f = std::fopen(Path(r).c_str(), "w+b");
    if (f == nullptr) throw IoError(Path(r) + ": cannot create a temporary row file");
    files_[static_cast<std::size_t>(r)] = f;
  }
}

WallRowFiles::~WallRowFiles() {
  for (std::FILE* f : files_)
    if (f != nullptr) std::fclose(f);
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

std::string WallRowFiles::Path(int row) const { return dir_ + "/row" + std::to_string(row); }

void WallRowFiles::Add(const WallCorner (&corners)[3]) {
  const Eigen::Vector2d uv[3] = {corners[0].uv_m, corners[1].uv_m, corners[2].uv_m};
  cv::Rect covered;
  if (!render::CoveredPixels(image_, uv, 3, &covered)) return;
  for (int r = covered.y / grid_.tile_height_px; r <= (covered.br().y - 1) / grid_.tile_height_px;
       ++r) {
    std::fwrite(corners, sizeof(WallCorner), 3, files_[static_cast<std::size_t>(r)]);
    ++entries_;
  }
}

void WallRowFiles::Finish() {
  for (int r = 0; r < grid_.rows(); ++r)
    if (std::fflush(files_[static_cast<std::size_t>(r)]) != 0 ||
        std::ferror(files_[static_cast<std::size_t>(r)]) != 0)
      throw IoError(Path(r) + ": cannot write the temporary row file (disk full?)");
}

render::WallMesh WallRowFiles::Row(int row) const {
  std::FILE* f = files_.at(static_cast<std::size_t>(row));
  std::fseek(f, 0, SEEK_END);
  const long bytes = std::ftell(f);
  std::fseek(f, 0, SEEK_SET);
  std::vector<WallCorner> corners(static_cast<std::size_t>(bytes) / sizeof(WallCorner));
  if (std::fread(corners.data(), sizeof(WallCorner), corners.size(), f) != corners.size())
    throw IoError(Path(row) + ": cannot read the temporary row file back");
  std::fseek(f, 0, SEEK_END);  // later Adds append
  render::WallMesh mesh;
  const std::size_t n = corners.size() - corners.size() % 3;
  mesh.uv_m.reserve(n);
  mesh.radial_m.reserve(n);
  mesh.value.reserve(n);
  if (colour_) mesh.rgb.reserve(n);
  if (textured_) mesh.tex.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const WallCorner& c = corners[i];
    mesh.uv_m.push_back(c.uv_m);
    mesh.radial_m.push_back(c.radial_m);
    mesh.value.push_back(c.value);
    if (colour_) mesh.rgb.emplace_back(c.rgb[0], c.rgb[1], c.rgb[2]);
    if (textured_) mesh.tex.emplace_back(c.tex[0], c.tex[1]);
  }
  mesh.faces.reserve(n / 3);
  for (std::size_t i = 0; i < n; i += 3) {
    const int k = static_cast<int>(i);
    mesh.faces.emplace_back(k, k + 1, k + 2);
  }
  return mesh;
}

}  // namespace flue::pipeline
