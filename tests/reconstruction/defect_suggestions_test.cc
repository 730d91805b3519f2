#include "reconstruction/defect_suggestions.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"

namespace flue::recon {
namespace {

// A deviation layer drawn by hand: running-bond masonry (joints recessed), a
// ramp round the wall (a polygonal section's leftover), sensor noise, a steel
// ladder, and three defects whose boxes the test knows.
struct Wall {
  cv::Mat deviation_mm;
  std::vector<std::pair<std::string, cv::Rect>> defects;  // category, pixels
};

struct Masonry {
  double mm_per_px = 2;
  double element_w_m = 0.25, element_h_m = 0.065, joint_m = 0.01, joint_depth_mm = 8;
  double width_m = 4, height_m = 3;
  bool ladder = true;
};

Wall Draw(const Masonry& m) {
  const double px = m.mm_per_px / 1000;
  const int w = static_cast<int>(m.width_m / px), h = static_cast<int>(m.height_m / px);
  Wall wall;
  cv::Mat d(h, w, CV_32FC1);
  cv::randn(d, 0, 0.3);
  const double course = m.element_h_m + m.joint_m, pitch = m.element_w_m + m.joint_m;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = x * px, v = y * px;
      const int row = static_cast<int>(std::floor(v / course));
      const double along = std::fmod(u + (row % 2 ? pitch / 2 : 0), pitch);
      const bool joint = std::fmod(v, course) < m.joint_m || along < m.joint_m;
      d.at<float>(y, x) += static_cast<float>((joint ? m.joint_depth_mm : 0) +
                                              5 * std::sin(2 * M_PI * u / 1.5));
    }
  const auto at = [&](double u, double v) {
    return cv::Point(static_cast<int>(u / px), static_cast<int>(v / px));
  };
  // A missing brick (30 mm), a spall (10 mm), a crack (3 mm wide, 4 mm deep).
  const cv::Rect brick(at(1.0, 1.2), at(1.26, 1.27));
  d(brick) += 30;
  wall.defects.emplace_back("missing_brick", brick);
  cv::Mat spall(d.size(), CV_8UC1, cv::Scalar(0));
  cv::ellipse(spall, at(2.5, 1.5), cv::Size(static_cast<int>(0.08 / px), static_cast<int>(0.06 / px)),
              0, 0, 360, cv::Scalar(255), cv::FILLED);
  cv::add(d, cv::Scalar(10), d, spall);
  wall.defects.emplace_back("spalling", cv::boundingRect(spall));
  std::vector<cv::Point> crack = {at(3.2, 0.5), at(3.23, 0.6), at(3.21, 0.7), at(3.26, 0.8),
                                  at(3.3, 0.9), at(3.28, 1.0), at(3.32, 1.1)};
  cv::Mat line(d.size(), CV_8UC1, cv::Scalar(0));
  cv::polylines(line, crack, false, cv::Scalar(255), std::max(1, static_cast<int>(0.003 / px)));
  cv::add(d, cv::Scalar(4), d, line);
  wall.defects.emplace_back("crack", cv::boundingRect(line));
  if (m.ladder)
    for (double rail : {0.3, 0.7}) d(cv::Rect(at(rail - 0.02, 0), at(rail + 0.02, m.height_m))) = -100;
  wall.deviation_mm = d;
  return wall;
}

void ExpectTheDefectsAndNothingElse(const Masonry& m) {
  const Wall wall = Draw(m);
  DefectSuggestOptions o;
  o.mm_per_px = m.mm_per_px;
  DefectBlockSummary s;
  const std::vector<DefectCandidate> found = SuggestDefectsInBlock(wall.deviation_mm, o, &s);

  std::printf("%zu candidates, course pitch %d px, %zu joint chains, %zu px masked\n",
              found.size(), s.course_pitch_px, s.joint_pieces, s.masked_installation_px);
  for (const DefectCandidate& c : found)
    std::printf("  %s at %d,%d %dx%d depth %.1f mm\n", c.category.c_str(), c.box.x, c.box.y,
                c.box.width, c.box.height, c.depth_mm);
  for (const auto& [category, box] : wall.defects) {
    const cv::Rect grown(box.x - 5, box.y - 5, box.width + 10, box.height + 10);
    const bool hit = std::any_of(found.begin(), found.end(), [&](const DefectCandidate& c) {
      return c.category == category && (c.box & grown).area() > 0;
    });
    EXPECT_TRUE(hit) << category;
  }
  for (const DefectCandidate& c : found) {
    const bool true_one = std::any_of(wall.defects.begin(), wall.defects.end(), [&](const auto& d) {
      const cv::Rect grown(d.second.x - 10, d.second.y - 10, d.second.width + 20, d.second.height + 20);
      return (c.box & grown).area() > 0;
    });
    EXPECT_TRUE(true_one) << c.category << " at " << c.box.x << "," << c.box.y;
  }
  EXPECT_NEAR(s.course_pitch_px, (m.element_h_m + m.joint_m) / (m.mm_per_px / 1000), 2);
  if (m.ladder) {
    EXPECT_GT(s.masked_installation_px, 0u);
  }
}

TEST(DefectSuggestions, BrickWallWithALadder) { ExpectTheDefectsAndNothingElse({}); }

TEST(DefectSuggestions, StoneworkAtAnotherScale) {
  Masonry stone;
  stone.mm_per_px = 1.5;
  stone.element_w_m = 0.99;
  stone.element_h_m = 0.49;
  stone.joint_depth_mm = 6;
  stone.ladder = false;
  stone.width_m = 4;
  stone.height_m = 2.5;
  ExpectTheDefectsAndNothingElse(stone);
}

TEST(DefectSuggestions, BadInputIsAClearError) {
  DefectSuggestOptions o;
  EXPECT_THROW(SuggestDefectsInBlock(cv::Mat(10, 10, CV_8UC1), o), InputError);
  o.mm_per_px = 0;
  EXPECT_FALSE(o.Check().empty());
  o = {};
  o.max_area_m2 = o.min_area_m2 / 2;
  EXPECT_FALSE(o.Check().empty());
  EXPECT_TRUE(SuggestDefectsInBlock(cv::Mat(), {}).empty());
}

}  // namespace
}  // namespace flue::recon
