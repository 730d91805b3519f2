#pragma once

// Brickwork with mortar joints and noise, as a wall's colour tiles (JPEG tiles
// of realistic size) or its deviation layer's false colour (joints deeper): the
// synthetic walls of the report and review benches. Pixels of the whole wall in
// `r`; `course_px` and `brick_px` the pitches, `joint_px` the mortar's width;
// each course shifted by half a brick.

#include <cstdint>

#include <opencv2/core.hpp>

namespace flue::bench {

inline cv::Mat Bricks(const cv::Rect& r, bool deviation, int course_px, int brick_px,
                      int joint_px) {
  cv::Mat out(r.size(), CV_8UC3);
  std::uint32_t seed = static_cast<std::uint32_t>(r.y * 7919 + r.x);
  for (int y = 0; y < r.height; ++y) {
    const int gy = r.y + y, course = gy / course_px;
    auto* row = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < r.width; ++x) {
      const int gx = r.x + x + (course % 2) * (brick_px / 2);
      const bool joint = gy % course_px < joint_px || gx % brick_px < joint_px;
      seed = seed * 1664525u + 1013904223u;
      const int n = static_cast<int>(seed >> 27) - 16;
      if (deviation)
        row[x] = joint ? cv::Vec3b(40, 40, 200) : cv::Vec3b(60, static_cast<uchar>(180 + n), 60);
      else
        row[x] = joint ? cv::Vec3b(static_cast<uchar>(150 + n), static_cast<uchar>(150 + n), 150)
                       : cv::Vec3b(static_cast<uchar>(50 + n), static_cast<uchar>(60 + n),
                                   static_cast<uchar>(140 + (course * 37) % 40 + n));
    }
  }
  return out;
}

}  // namespace flue::bench
