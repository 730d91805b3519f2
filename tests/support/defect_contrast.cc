#include "tests/support/defect_contrast.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "io/tiled_tiff_reader.h"

namespace flue::io::testing {
namespace {

double Median(std::vector<float> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

io::ChimneyAxis TrueAxis(double mean_radius_m) {
  io::ChimneyAxis axis;
  axis.radius_m = mean_radius_m;
  return axis;
}

std::vector<DefectContrast> DefectContrasts(const std::string& wall_dir,
                                            const std::string& defects_json) {
  std::ifstream wall_in(wall_dir + "/wall.json"), defects_in(defects_json);
  const nlohmann::json wall = nlohmann::json::parse(wall_in);
  const nlohmann::json defects = nlohmann::json::parse(defects_in);
  const double s = wall.at("mm_per_px").get<double>() / 1000;
  const double u0 = wall.at("u_min_m"), v0 = wall.at("v_max_m");
  const cv::Rect image(0, 0, wall.at("width_px"), wall.at("height_px"));
  io::TiledTiffReader reader(wall_dir + "/deviation_mm.tif");
  const auto pixel = [&](double u, double v) { return cv::Point2d((u - u0) / s, (v0 - v) / s); };
  std::vector<DefectContrast> out;
  for (const nlohmann::json& d : defects.at("defects")) {
    DefectContrast c;
    c.id = d.at("id");
    c.type = d.at("type");
    c.depth_mm = d.at("depth_mm");
    const bool crack = c.type == "crack";
    if (crack) c.width_mm = d.at("width_mm");
    // The region of interest around the defect, with its distance field.
    std::vector<cv::Point2d> line;
    cv::Rect2d box;
    if (crack) {
      for (const nlohmann::json& q : d.at("polyline_uv_m")) line.push_back(pixel(q[0], q[1]));
      box = cv::boundingRect(std::vector<cv::Point2f>(line.begin(), line.end()));
    } else {
      const double w = d.at("size_m")[0], h = d.at("size_m")[1];
      const cv::Point2d a =
          pixel(d.at("u_m").get<double>() - w / 2, d.at("v_m").get<double>() + h / 2);
      box = cv::Rect2d(a.x, a.y, w / s, h / s);
    }
    const double margin = 0.09 / s;
    const cv::Rect roi = cv::Rect(static_cast<int>(std::floor(box.x - margin)),
                                  static_cast<int>(std::floor(box.y - margin)),
                                  static_cast<int>(std::ceil(box.width + 2 * margin)) + 1,
                                  static_cast<int>(std::ceil(box.height + 2 * margin)) + 1) &
                         image;
    if (roi.empty()) continue;
    const cv::Mat value = reader.ReadRegion(0, roi);
    std::vector<float> inside, ring;
    std::vector<cv::Point> inside_at, ring_at;
    std::size_t inside_pixels = 0, ring_pixels = 0;
    cv::Mat distance;  // cracks: pixels from the centre line
    if (crack) {
      cv::Mat off(roi.size(), CV_8UC1, cv::Scalar(255));
      std::vector<cv::Point> points;
      for (const cv::Point2d& p : line)
        points.emplace_back(static_cast<int>(std::floor(p.x)) - roi.x,
                            static_cast<int>(std::floor(p.y)) - roi.y);
      cv::polylines(off, points, false, cv::Scalar(0), 1);
      cv::distanceTransform(off, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    }
    for (int y = 0; y < roi.height; ++y)
      for (int x = 0; x < roi.width; ++x) {
        const double px = roi.x + x + 0.5, py = roi.y + y + 0.5;
        bool in = false, around = false;
        if (crack) {
          const double dist = distance.at<float>(y, x);
          in = dist <= std::max(c.width_mm / 2000 / s, 0.5);
          around = dist >= 0.02 / s && dist <= 0.05 / s;
        } else {
          const double dx = std::max({box.x - px, px - box.br().x, 0.0});
          const double dy = std::max({box.y - py, py - box.br().y, 0.0});
          const double outside = std::hypot(dx, dy);
          const double inset = std::min({px - box.x, box.br().x - px, py - box.y, box.br().y - py});
          in = inset >= 0.01 / s;
          around = outside >= 0.03 / s && outside <= 0.08 / s;
        }
        const float v = value.at<float>(y, x);
        inside_pixels += in ? 1 : 0;
        ring_pixels += around ? 1 : 0;
        if (!std::isfinite(v)) continue;
        if (in) {
          inside.push_back(v);
          inside_at.emplace_back(x, y);
        }
        if (around) {
          ring.push_back(v);
          ring_at.emplace_back(x, y);
        }
      }
    c.covered = inside_pixels > 0 ? static_cast<double>(inside.size()) / inside_pixels : 0;
    c.ring_covered = ring_pixels > 0 ? static_cast<double>(ring.size()) / ring_pixels : 0;
    if (inside.empty() || ring.size() < 20) {
      out.push_back(c);
      continue;
    }
    // The local background: a plane through the ring (least squares), so the
    // wall's slope near an octagon's corner is not counted as noise.
    cv::Mat a(static_cast<int>(ring.size()), 3, CV_64FC1),
        b(static_cast<int>(ring.size()), 1, CV_64FC1);
    for (std::size_t k = 0; k < ring.size(); ++k) {
      a.at<double>(static_cast<int>(k), 0) = 1;
      a.at<double>(static_cast<int>(k), 1) = ring_at[k].x;
      a.at<double>(static_cast<int>(k), 2) = ring_at[k].y;
      b.at<double>(static_cast<int>(k), 0) = ring[k];
    }
    cv::Mat plane;
    cv::solve(a, b, plane, cv::DECOMP_SVD);
    const auto background = [&](const cv::Point& q) {
      return plane.at<double>(0) + plane.at<double>(1) * q.x + plane.at<double>(2) * q.y;
    };
    for (std::size_t k = 0; k < ring.size(); ++k)
      ring[k] = static_cast<float>(ring[k] - background(ring_at[k]));
    for (std::size_t k = 0; k < inside.size(); ++k)
      inside[k] = static_cast<float>(inside[k] - background(inside_at[k]));
    const double ring_median = Median(ring);
    std::vector<float> spread;
    for (const float v : ring) spread.push_back(static_cast<float>(std::abs(v - ring_median)));
    c.signal_mm = Median(inside) - ring_median;
    c.sigma_mm = 1.4826 * Median(spread);
    out.push_back(c);
  }
  return out;
}

}  // namespace flue::io::testing
