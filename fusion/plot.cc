#include "fusion/plot.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fusion/pose_source.h"
#include "io/error.h"
#include "reconstruction/imu_preintegration.h"

namespace flue::fusion {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr int kLeft = 90, kRight = 20, kTop = 50, kGap = 30;

// A panel's value of a pose at t (NaN where there is none).
using Value = std::function<double(const io::StampedPose&)>;

struct Panel {
  std::string label;
  Value value;
  bool wraps = false;  // an angle: a jump of over 180 breaks the line
  bool needs_truth = false;
};

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

void DrawPanel(cv::Mat& image, const cv::Rect& box, const Panel& panel,
               const std::vector<PlotSeries>& series, std::int64_t t0, double span_s) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const PlotSeries& s : series) {
    for (const io::StampedPose& p : s.poses->poses()) {
      const double v = panel.value(p);
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  }
  cv::rectangle(image, box, cv::Scalar(0, 0, 0), 1);
  cv::putText(image, panel.label, {box.x + 6, box.y + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (int i = 0; i <= 10; ++i) {  // time ticks
    const int x = box.x + static_cast<int>(std::lround(box.width * i / 10.0));
    cv::line(image, {x, box.y + box.height}, {x, box.y + box.height + 4}, cv::Scalar(0, 0, 0), 1);
    cv::putText(image, Number(span_s * i / 10), {x - 10, box.y + box.height + 16},
                cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  if (!(hi >= lo)) return;
  if (hi - lo < 1e-9) lo -= 0.5, hi += 0.5;
  const double pad = 0.05 * (hi - lo);
  lo -= pad, hi += pad;
  for (int i = 0; i <= 4; ++i) {
    const double v = lo + (hi - lo) * i / 4;
    const int y = box.y + box.height - static_cast<int>(std::lround(box.height * i / 4.0));
    cv::line(image, {box.x, y}, {box.x + box.width, y}, cv::Scalar(225, 225, 225), 1);
    cv::putText(image, Number(v), {8, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  const auto to_px = [&](std::int64_t t, double v) {
    const double x = box.x + box.width * ((t - t0) * 1e-9) / span_s;
    const double y = box.y + box.height * (hi - v) / (hi - lo);
    return cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
  };
  for (const PlotSeries& s : series) {
    const cv::Scalar colour(s.bgr[0], s.bgr[1], s.bgr[2]);
    double previous = kNan;
    cv::Point last;
    for (const io::StampedPose& p : s.poses->poses()) {
      const double v = panel.value(p);
      const cv::Point point = to_px(p.t_ns, v);
      if (std::isfinite(v) && std::isfinite(previous) &&
          !(panel.wraps && std::abs(v - previous) > 180)) {
        cv::line(image, last, point, colour, s.thickness, cv::LINE_AA);
      }
      previous = v;
      last = point;
    }
  }
}

}  // namespace

void WriteFusionPlot(const std::string& png_path, const std::vector<PlotSeries>& series,
                     const io::Trajectory* truth, const PlotOptions& o) {
  std::vector<PlotSeries> drawn;
  for (const PlotSeries& s : series)
    if (s.poses != nullptr && !s.poses->empty()) drawn.push_back(s);
  if (drawn.empty()) throw InputError(png_path + ": nothing to plot");
  std::int64_t t0 = drawn.front().poses->start_ns(), t1 = drawn.front().poses->end_ns();
  for (const PlotSeries& s : drawn) {
    t0 = std::min(t0, s.poses->start_ns());
    t1 = std::max(t1, s.poses->end_ns());
  }
  const double span_s = std::max(1e-3, (t1 - t0) * 1e-9);
  const auto truth_at = [truth](std::int64_t t) -> const io::PoseSample {
    return truth->At(t, 1'000'000'000);
  };
  std::vector<Panel> panels;
  panels.reserve(6);
  for (int axis = 0; axis < 3; ++axis) {
    panels.push_back({std::string(1, "xyz"[axis]) + " [m]", [axis](const io::StampedPose& p) {
                        return p.world_from_body.translation()[axis];
                      }});
  }
  panels.push_back(
      {"yaw [deg]",
       [](const io::StampedPose& p) { return YawRad(p.world_from_body.linear()) * 180 / M_PI; },
       true});
  if (truth != nullptr && !truth->empty()) {
    panels.push_back({"yaw error [deg]", [&](const io::StampedPose& p) {
                        const io::PoseSample s = truth_at(p.t_ns);
                        if (s.status != io::PoseLookup::kOk) return kNan;
                        return WrapAngle(YawRad(p.world_from_body.linear()) -
                                         YawRad(s.world_from_body.linear())) *
                               180 / M_PI;
                      }});
    panels.push_back(
        {"position error [m]", [&](const io::StampedPose& p) {
           const io::PoseSample s = truth_at(p.t_ns);
           if (s.status != io::PoseLookup::kOk) return kNan;
           return (p.world_from_body.translation() - s.world_from_body.translation()).norm();
         }});
  }
  const int height = kTop + static_cast<int>(panels.size()) * (o.panel_height_px + kGap) + 20;
  cv::Mat image(height, o.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(image, o.title, {kLeft, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  int x = kLeft;
  for (const PlotSeries& s : drawn) {  // legend
    cv::line(image, {x, 36}, {x + 24, 36}, cv::Scalar(s.bgr[0], s.bgr[1], s.bgr[2]), 3);
    cv::putText(image, s.name, {x + 30, 40}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    x += 40 + 10 * static_cast<int>(s.name.size()) + 20;
  }
  const int plot_width = o.width_px - kLeft - kRight;
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const cv::Rect box(kLeft, kTop + static_cast<int>(i) * (o.panel_height_px + kGap), plot_width,
                       o.panel_height_px);
    DrawPanel(image, box, panels[i], drawn, t0, span_s);
  }
  cv::putText(image, "time [s] from the start; span " + Number(span_s) + " s", {kLeft, height - 6},
              cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(png_path, image)) throw IoError(png_path + ": cannot write the plot");
}

}  // namespace flue::fusion
