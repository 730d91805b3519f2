// flue report: the defects' section of data.js, their wall crops and the
// crops of the source images that saw them.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/tiled_tiff_reader.h"
#include "pipeline/report_parts.h"
#include "pipeline/report_pyramid.h"

namespace flue::pipeline {
namespace fs = std::filesystem;
namespace {

// The defect's rectangle in full-resolution wall pixels (a point: its pixel).
cv::Rect2d DefectPixels(const io::WallImageGrid& wall, const io::DefectRecord& d) {
  const Eigen::Vector2d c = wall.ImageAt({d.u_m, d.v_m});
  const double w = d.width_m / wall.MetresPerPx(), h = d.height_m / wall.MetresPerPx();
  return {c.x() - w / 2, c.y() - h / 2, w, h};
}

bool OnWall(const io::WallImageGrid& wall, const cv::Rect2d& r) {
  const Eigen::Vector2d c(r.x + r.width / 2, r.y + r.height / 2);
  return c.x() >= 0 && c.y() >= 0 && c.x() < wall.width_px && c.y() < wall.height_px;
}

// The deepest deviation (98th percentile, mm, + is deeper) inside a box, or
// within 5 cm of a point; NaN when the layer has no wall there.
double DepthMm(io::TiledTiffReader& deviation, const io::WallImageGrid& wall, const cv::Rect2d& r) {
  const double reach = 0.05 / wall.MetresPerPx();
  const cv::Rect2d area =
      r.area() > 0 ? r : cv::Rect2d(r.x - reach, r.y - reach, 2 * reach, 2 * reach);
  const cv::Rect px =
      cv::Rect(static_cast<int>(std::floor(area.x)), static_cast<int>(std::floor(area.y)),
               static_cast<int>(std::ceil(area.width)) + 1,
               static_cast<int>(std::ceil(area.height)) + 1) &
      cv::Rect(cv::Point(0, 0), deviation.LevelSize(0));
  if (px.empty()) return NAN;
  const cv::Mat values = deviation.ReadRegion(0, px);
  std::vector<float> finite;
  finite.reserve(values.total());
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x)
      if (std::isfinite(values.at<float>(y, x))) finite.push_back(values.at<float>(y, x));
  if (finite.empty()) return NAN;
  const std::size_t k = std::min(finite.size() - 1, finite.size() * 98 / 100);
  std::nth_element(finite.begin(), finite.begin() + static_cast<std::ptrdiff_t>(k), finite.end());
  return finite[k];
}

// The wall round the defect, outlined, from the colour pyramid.
std::string WallCrop(const ReportInputs& in, const io::DefectRecord& d, const cv::Rect2d& r) {
  const io::DeepZoomInfo& dzi = *in.colour;
  const ReportOptions& o = *in.options;
  const double margin = o.crop_margin_m / in.wall->MetresPerPx();
  const cv::Rect full(static_cast<int>(r.x - margin), static_cast<int>(r.y - margin),
                      static_cast<int>(r.width + 2 * margin),
                      static_cast<int>(r.height + 2 * margin));
  const int level = LevelForPixels(dzi, full, o.crop_px);
  const double s = dzi.LevelScale(level);
  const cv::Rect at_level(static_cast<int>(std::floor(full.x * s)),
                          static_cast<int>(std::floor(full.y * s)),
                          std::max(1, static_cast<int>(std::ceil(full.width * s))),
                          std::max(1, static_cast<int>(std::ceil(full.height * s))));
  // The crop keeps its place when it reaches over the wall's edge (black there).
  cv::Mat crop(at_level.height, at_level.width, CV_8UC3, cv::Scalar::all(0));
  const Eigen::Vector2i ls = dzi.LevelSize(level);
  const cv::Rect inside = at_level & cv::Rect(0, 0, ls.x(), ls.y());
  if (!inside.empty()) DeepZoomRegion(dzi, level, inside).copyTo(crop(inside - at_level.tl()));
  const double fit = std::min(1.0 * o.crop_px / std::max(crop.cols, crop.rows), 8.0);
  cv::resize(crop, crop, cv::Size(), fit, fit, fit > 1 ? cv::INTER_CUBIC : cv::INTER_AREA);
  const double k = s * fit;
  const cv::Point2d tl((r.x * s - at_level.x) * fit, (r.y * s - at_level.y) * fit);
  const cv::Scalar red(40, 40, 230);
  if (d.IsBox())
    cv::rectangle(crop, cv::Point(cvRound(tl.x), cvRound(tl.y)),
                  cv::Point(cvRound(tl.x + r.width * k), cvRound(tl.y + r.height * k)), red, 2,
                  cv::LINE_AA);
  else
    cv::circle(crop, cv::Point(cvRound(tl.x), cvRound(tl.y)), std::max(8, crop.cols / 24), red, 2,
               cv::LINE_AA);
  return WriteReportImage(in, "defect_" + std::to_string(d.id) + ".jpg", crop);
}

// The best source images round the defect's point, with it marked.
nlohmann::json SourceViews(const ReportInputs& in, const io::DefectRecord& d,
                           nlohmann::json& problems, ReportSummary& summary) {
  nlohmann::json views = nlohmann::json::array();
  const ReportOptions& o = *in.options;
  if (!in.flight) {
    problems.push_back("no source images: " + in.flight_problem);
    return views;
  }
  if (!o.find_views) {
    problems.push_back("no source images: this build of the report finds none");
    return views;
  }
  const Eigen::Vector2d uv(d.u_m, d.v_m);
  const std::vector<ReportSourceView> seen =
      o.find_views(*in.flight, in.wall->WorldPoint(uv), in.wall->WorldInwardNormal(uv));
  if (seen.empty()) problems.push_back("no image of the flight saw this defect");
  int kept = 0;
  for (const ReportSourceView& v : seen) {
    if (kept >= o.views_per_defect) break;
    if (!fs::exists(v.path)) {
      problems.push_back("source image " + v.path + " is missing");
      ++kept;  // its place in the report says so
      continue;
    }
    const cv::Mat image = cv::imread(v.path, cv::IMREAD_COLOR);
    if (image.empty()) {
      problems.push_back("source image " + v.path + " cannot be read");
      ++kept;
      continue;
    }
    const int half = std::min({o.crop_px / 2, image.cols / 2, image.rows / 2});
    const cv::Point c(std::clamp(static_cast<int>(v.pixel.x()), half, image.cols - half),
                      std::clamp(static_cast<int>(v.pixel.y()), half, image.rows - half));
    cv::Mat crop = image(cv::Rect(c.x - half, c.y - half, 2 * half, 2 * half)).clone();
    const cv::Point at(static_cast<int>(v.pixel.x()) - (c.x - half),
                       static_cast<int>(v.pixel.y()) - (c.y - half));
    cv::circle(crop, at, std::max(8, half / 8), cv::Scalar(40, 40, 230), 2, cv::LINE_AA);
    const std::string file = WriteReportImage(
        in, "defect_" + std::to_string(d.id) + "_view" + std::to_string(kept + 1) + ".jpg", crop);
    views.push_back({{"file", file},
                     {"image", fs::path(v.path).filename().string()},
                     {"angle_deg", v.angle_deg},
                     {"distance_m", v.distance_m}});
    ++summary.source_crops;
    ++kept;
  }
  return views;
}

}  // namespace

nlohmann::json DefectsJson(const ReportInputs& in, const std::vector<io::DefectRecord>& defects,
                           ReportSummary& summary) {
  nlohmann::json out = nlohmann::json::array();
  std::unique_ptr<io::TiledTiffReader> deviation;
  if (in.wall) {
    const std::string tif = (fs::path(in.wall->folder) / "deviation_mm.tif").string();
    if (fs::exists(tif)) deviation = std::make_unique<io::TiledTiffReader>(tif);
  }
  std::size_t done = 0;
  for (const io::DefectRecord& d : defects) {
    nlohmann::json j = {{"id", d.id},
                        {"category", d.category},
                        {"severity", d.severity},
                        {"note", d.note},
                        {"u_m", d.u_m},
                        {"v_m", d.v_m},
                        {"width_m", d.width_m},
                        {"height_m", d.height_m},
                        {"box", d.IsBox()},
                        {"created_unix_s", d.created_unix_s}};
    nlohmann::json problems = nlohmann::json::array();
    if (!d.image.empty()) {
      j["inspection_image"] = fs::path(d.image).filename().string();
      if (!fs::exists(d.image)) problems.push_back("source image " + d.image + " is missing");
    }
    j["on_wall"] = false;
    if (!in.wall) {
      problems.push_back("the project names no wall: the defect cannot be placed");
    } else {
      const io::WallImageGrid& wall = *in.wall;
      const cv::Rect2d r = DefectPixels(wall, d);
      j["theta_deg"] = wall.ThetaDeg({d.u_m, d.v_m});
      j["px"] = {r.x, r.y, r.width, r.height};
      if (!OnWall(wall, r)) {
        ++summary.defects_outside;
        char text[200];
        std::snprintf(text, sizeof text,
                      "outside the wall: u %.3f m, v %.3f m is not in u [%.3f, %.3f] m, v [%.3f, "
                      "%.3f] m",
                      d.u_m, d.v_m, wall.u_min_m, wall.u_min_m + wall.width_px * wall.MetresPerPx(),
                      wall.v_min_m, wall.v_max_m);
        problems.push_back(text);
      } else {
        j["on_wall"] = true;
        const double depth = deviation ? DepthMm(*deviation, wall, r) : NAN;
        if (std::isfinite(depth))
          j["depth_mm"] = depth;
        else
          problems.push_back(deviation ? "no depth: the deviation layer has no wall here"
                                       : "no depth: the wall has no deviation layer");
        if (in.colour) j["crop"] = WallCrop(in, d, r);
        j["views"] = SourceViews(in, d, problems, summary);
      }
    }
    j["problems"] = problems;
    // A flight missing for every defect is said once, by the report (ReadInputs).
    for (const auto& p : problems)
      if (in.flight || p.get<std::string>().rfind("no source images:", 0) != 0)
        summary.problems.push_back("defect " + std::to_string(d.id) + ": " + p.get<std::string>());
    out.push_back(std::move(j));
    ReportProgress(in.options->progress, {"defects", ++done, defects.size()});
  }
  return out;
}

}  // namespace flue::pipeline
