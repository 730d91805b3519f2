#include "pipeline/landing_job.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/elevation_grid.h"
#include "io/error.h"
#include "io/json_file.h"

namespace flue::pipeline {

namespace {

namespace fs = std::filesystem;

// A per-cell layer as the elevation TIFFs lay it out: north (+y) up.
cv::Mat NorthUp(const io::ElevationGrid& g, const std::vector<float>& layer) {
  cv::Mat image(g.height, g.width, CV_32FC1);
  for (int j = 0; j < g.height; ++j) {
    float* row = image.ptr<float>(g.height - 1 - j);
    for (int i = 0; i < g.width; ++i) row[i] = layer[g.Index(i, j)];
  }
  return image;
}

void Write(const fs::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image)) throw IoError(path.string() + ": cannot write");
}

cv::Mat Picture(const io::ElevationGrid& g, const plan::LandingResult& r, int scale) {
  float lo = std::numeric_limits<float>::max(), hi = -lo;
  for (const float h : g.height_m) {
    if (std::isfinite(h)) lo = std::min(lo, h), hi = std::max(hi, h);
  }
  cv::Mat grey(g.height, g.width, CV_8UC1, cv::Scalar(0));
  cv::Mat unusable(g.height, g.width, CV_8UC1, cv::Scalar(0));
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const float h = g.height_m[g.Index(i, j)];
      const int row = g.height - 1 - j;
      if (!std::isfinite(h)) {
        unusable.at<std::uint8_t>(row, i) = 1;
        continue;
      }
      const float t = hi > lo ? (h - lo) / (hi - lo) : 0.5f;
      grey.at<std::uint8_t>(row, i) = static_cast<std::uint8_t>(std::lround(255 * t));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_VIRIDIS);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const int row = g.height - 1 - j;
      cv::Vec3b& c = colour.at<cv::Vec3b>(row, i);
      if (unusable.at<std::uint8_t>(row, i)) {
        c = cv::Vec3b(0, 0, 0);
      } else if (r.safe_mask[g.Index(i, j)]) {
        c = cv::Vec3b(c[0] / 2, static_cast<std::uint8_t>((c[1] + 255) / 2), c[2] / 2);
      }
    }
  }
  cv::Mat big;
  cv::resize(colour, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  if (r.found) {
    const cv::Point centre(static_cast<int>((r.cell.x() + 0.5) * scale),
                           static_cast<int>((g.height - 1 - r.cell.y() + 0.5) * scale));
    cv::circle(big, centre, std::max(2, scale), cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA);
  }
  return big;
}

}  // namespace

std::string LandingJobOptions::Check() const {
  if (input.empty()) return "no elevation map given";
  if (out_dir.empty()) return "no output folder given";
  if (png_scale < 1 || png_scale > 16) return "picture scale must be in [1, 16]";
  return landing.Check();
}

plan::LandingResult RunLanding(const LandingJobOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const io::ElevationGrid grid = io::ReadElevationGrid(o.input, o.cell_m);
  const plan::LandingResult r = plan::FindLandingSpot(grid, o.landing);
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) throw IoError(o.out_dir + ": cannot create: " + ec.message());
  const fs::path out(o.out_dir);
  std::vector<float> safe(r.safe_mask.begin(), r.safe_mask.end());
  Write(out / "safe_mask.tif", NorthUp(grid, safe));
  Write(out / "cost.tif", NorthUp(grid, r.cost_map));
  cv::Mat picture = Picture(grid, r, o.png_scale);
  if (r.found) {
    // The footprint, to scale.
    const double px_per_m = o.png_scale / grid.cell_m;
    const cv::Point centre(static_cast<int>((r.cell.x() + 0.5) * o.png_scale),
                           static_cast<int>((grid.height - 1 - r.cell.y() + 0.5) * o.png_scale));
    cv::circle(picture, centre, static_cast<int>(std::lround(o.landing.radius_m * px_per_m)),
               cv::Scalar(0, 0, 255), std::max(1, o.png_scale / 2), cv::LINE_AA);
  }
  Write(out / "landing.png", picture);
  const plan::LandingOptions& lo = o.landing;
  nlohmann::json j;
  j["found"] = r.found;
  if (r.found) {
    j["spot_m"] = {r.spot_m.x(), r.spot_m.y(), r.spot_m.z()};
    j["cell"] = {r.cell.x(), r.cell.y()};
    j["cost"] = r.cost;
    j["clearance_m"] = r.clearance_m;
  } else {
    j["reason"] = r.reason;
  }
  j["method"] = plan::LandingMethodName(r.method);
  j["frame"] = "the elevation map's world frame (z up); cell (i, j) as io/elevation_grid.h";
  j["options"] = {{"radius_m", lo.radius_m},
                  {"height_tol_m", lo.height_tol_m},
                  {"max_sigma_m", lo.max_sigma_m},
                  {"max_slope_deg", lo.max_slope_deg},
                  {"landing_error_m", lo.landing_error_m},
                  {"min_coverage", lo.min_coverage},
                  {"box_area_factor", lo.box_area_factor}};
  j["input"] = o.input;
  j["cells"] = {grid.width, grid.height};
  j["cell_m"] = grid.cell_m;
  j["usable_cells"] = r.usable_cells;
  j["safe_cells"] = r.safe_cells;
  if (r.method == plan::LandingMethod::kShiftBox && r.ground_inliers > 0) {
    j["ground_plane"] = {r.ground_plane.x(), r.ground_plane.y(), r.ground_plane.z()};
    j["ground_cells"] = r.ground_inliers;
  }
  j["seconds"] = r.seconds;
  io::WriteJsonFile((out / "landing.json").string(), j);
  return r;
}

Eigen::Vector3d ReadLandingSpot(const std::string& path) {
  const fs::path file = fs::is_directory(path) ? fs::path(path) / "landing.json" : fs::path(path);
  if (!fs::exists(file)) {
    throw InputError(file.string() + ": does not exist (give a `flue landing` output folder)");
  }
  const nlohmann::json j = io::ReadJsonFile(file.string());
  try {
    if (!j.at("found").get<bool>()) {
      throw InputError(file.string() + ": no safe spot: " + j.value("reason", std::string("?")));
    }
    const auto& s = j.at("spot_m");
    return {s.at(0).get<double>(), s.at(1).get<double>(), s.at(2).get<double>()};
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string() + ": not a flue landing result: " + e.what());
  }
}

}  // namespace flue::pipeline
