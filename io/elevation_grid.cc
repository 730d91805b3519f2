#include "io/elevation_grid.h"

#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/error.h"
#include "io/json_file.h"

namespace flue::io {

namespace {

namespace fs = std::filesystem;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The grid's rows in TIFF order: north (+y) up.
void WriteLayer(const fs::path& path, const ElevationGrid& g, const std::vector<float>& layer) {
  cv::Mat image(g.height, g.width, CV_32FC1);
  for (int j = 0; j < g.height; ++j) {
    float* row = image.ptr<float>(g.height - 1 - j);
    for (int i = 0; i < g.width; ++i) row[i] = layer[g.Index(i, j)];
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image);
  } catch (const cv::Exception& e) {
    throw IoError(path.string() + ": cannot write: " + e.what());
  }
  if (!ok) throw IoError(path.string() + ": cannot write the float TIFF");
}

cv::Mat ReadLayerImage(const fs::path& path) {
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw InputError(path.string() + ": cannot read it as an image");
  if (image.type() != CV_32FC1) {
    throw InputError(path.string() + ": not a one-channel float32 TIFF (an elevation layer)");
  }
  return image;
}

std::vector<float> FromImage(const cv::Mat& image, const ElevationGrid& g, const fs::path& path) {
  if (image.cols != g.width || image.rows != g.height) {
    throw InputError(path.string() + ": " + std::to_string(image.cols) + "x" +
                     std::to_string(image.rows) + " cells, elevation.json says " +
                     std::to_string(g.width) + "x" + std::to_string(g.height));
  }
  std::vector<float> layer(static_cast<std::size_t>(g.width) * g.height);
  for (int j = 0; j < g.height; ++j) {
    const float* row = image.ptr<float>(g.height - 1 - j);
    for (int i = 0; i < g.width; ++i) layer[g.Index(i, j)] = row[i];
  }
  return layer;
}

// Cell size and origin from elevation.json (size checked against the height layer later).
void ReadGeometry(const fs::path& json_path, ElevationGrid* g) {
  const nlohmann::json j = ReadJsonFile(json_path.string());
  try {
    g->width = j.at("width").get<int>();
    g->height = j.at("height").get<int>();
    g->cell_m = j.at("cell_m").get<double>();
    g->origin_m = Eigen::Vector2d(j.at("origin_m").at(0).get<double>(),
                                  j.at("origin_m").at(1).get<double>());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(json_path.string() + ": needs width, height, cell_m and origin_m [x, y]: " +
                     e.what());
  }
  if (!(g->cell_m > 0) || g->width <= 0 || g->height <= 0) {
    throw InputError(json_path.string() + ": width, height and cell_m must be positive");
  }
}

}  // namespace

ElevationGrid ElevationGrid::Unmeasured(int width, int height, double cell_m,
                                        const Eigen::Vector2d& origin_m) {
  if (width <= 0 || height <= 0 || !(cell_m > 0)) {
    throw InputError("elevation grid: size " + std::to_string(width) + "x" +
                     std::to_string(height) + " and cell " + std::to_string(cell_m) +
                     " m must be positive");
  }
  ElevationGrid g;
  g.width = width;
  g.height = height;
  g.cell_m = cell_m;
  g.origin_m = origin_m;
  const auto n = static_cast<std::size_t>(width) * height;
  g.height_m.assign(n, kNaN);
  g.variance_m2.assign(n, kNaN);
  g.observations.assign(n, 0.0f);
  return g;
}

Eigen::Vector2i ElevationGrid::CellOf(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d c = (p - origin_m) / cell_m;
  return {static_cast<int>(std::floor(c.x())), static_cast<int>(std::floor(c.y()))};
}

std::size_t ElevationGrid::MeasuredCount() const {
  std::size_t n = 0;
  for (const float h : height_m) n += std::isnan(h) ? 0 : 1;
  return n;
}

std::string ElevationGrid::Check() const {
  if (width <= 0 || height <= 0) return "elevation grid has no cells";
  if (!(cell_m > 0) || !std::isfinite(cell_m)) return "elevation grid cell size must be positive";
  if (!origin_m.allFinite()) return "elevation grid origin must be finite";
  const auto n = static_cast<std::size_t>(width) * height;
  if (height_m.size() != n || variance_m2.size() != n || observations.size() != n) {
    return "elevation grid layers must hold width x height cells";
  }
  return {};
}

void WriteElevationGrid(const std::string& dir, const ElevationGrid& grid,
                        const std::string& extra_json) {
  if (const std::string error = grid.Check(); !error.empty()) throw InputError(dir + ": " + error);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir + ": cannot create: " + ec.message());
  const fs::path root(dir);
  WriteLayer(root / "height.tif", grid, grid.height_m);
  WriteLayer(root / "variance.tif", grid, grid.variance_m2);
  WriteLayer(root / "observations.tif", grid, grid.observations);
  nlohmann::json j = nlohmann::json::object();
  if (!extra_json.empty()) {
    j = nlohmann::json::parse(extra_json, nullptr, false);
    if (!j.is_object()) throw InputError("elevation.json extra keys must be a JSON object");
  }
  j["width"] = grid.width;
  j["height"] = grid.height;
  j["cell_m"] = grid.cell_m;
  j["origin_m"] = {grid.origin_m.x(), grid.origin_m.y()};
  j["frame"] =
      "world, z up; cell (i, j) centre = origin_m + ((i + 0.5), (j + 0.5)) * cell_m; TIFF row 0 "
      "= grid row height - 1 (north up); NaN = unmeasured";
  j["layers"] = {"height.tif", "variance.tif", "observations.tif"};
  WriteJsonFile((root / "elevation.json").string(), j);
}

ElevationGrid ReadElevationGrid(const std::string& path, double cell_m) {
  const fs::path p(path);
  ElevationGrid g;
  fs::path height_path = p, dir = p.parent_path();
  if (fs::is_directory(p)) {
    dir = p;
    height_path = p / "height.tif";
    if (!fs::exists(dir / "elevation.json")) {
      throw InputError(path + ": no elevation.json (an elevation map directory has height.tif, "
                              "variance.tif, observations.tif and elevation.json)");
    }
  }
  if (!fs::exists(height_path)) throw InputError(height_path.string() + ": does not exist");
  const cv::Mat height_image = ReadLayerImage(height_path);
  if (fs::exists(dir / "elevation.json")) {
    ReadGeometry(dir / "elevation.json", &g);
  } else if (cell_m > 0) {
    g.width = height_image.cols;
    g.height = height_image.rows;
    g.cell_m = cell_m;
  } else {
    throw InputError(path + ": no elevation.json beside it; give the cell size");
  }
  g.height_m = FromImage(height_image, g, height_path);
  const bool with_layers = fs::is_directory(p);
  if (with_layers && fs::exists(dir / "variance.tif")) {
    g.variance_m2 = FromImage(ReadLayerImage(dir / "variance.tif"), g, dir / "variance.tif");
  } else {
    g.variance_m2.resize(g.height_m.size());
    for (std::size_t k = 0; k < g.height_m.size(); ++k) {
      g.variance_m2[k] = std::isnan(g.height_m[k]) ? kNaN : 0.0f;
    }
  }
  if (with_layers && fs::exists(dir / "observations.tif")) {
    g.observations =
        FromImage(ReadLayerImage(dir / "observations.tif"), g, dir / "observations.tif");
  } else {
    g.observations.resize(g.height_m.size());
    for (std::size_t k = 0; k < g.height_m.size(); ++k) {
      g.observations[k] = std::isnan(g.height_m[k]) ? 0.0f : 1.0f;
    }
  }
  return g;
}

}  // namespace flue::io
