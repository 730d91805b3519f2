// The report's pyramid cut: levels 0..L of a Deep Zoom image are the whole
// pyramid of level L's image, so a copy cut there reads back as a complete
// DZI with the same pixels; regions assembled from tiles equal the image's.

#include "pipeline/report_pyramid.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "io/deep_zoom.h"
#include "tests/support/flight_fixture.h"

namespace flue::pipeline {
namespace {

// A 1000 x 430 gradient with a pattern, so that any misplaced pixel shows.
cv::Mat Pattern() {
  cv::Mat m(430, 1000, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      m.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(x % 251), static_cast<uchar>(y % 241),
                                        static_cast<uchar>((x * 7 + y * 3) % 256));
  return m;
}

TEST(ReportPyramid, CarriedLevelIsTheFinestNoFinerThanAsked) {
  io::DeepZoomInfo info;
  info.width = 30000;
  info.height = 7600;
  info.max_level = io::DeepZoomMaxLevel({30000, 7600});
  EXPECT_EQ(CarriedLevel(info, 2, 2), info.max_level);
  EXPECT_EQ(CarriedLevel(info, 2, 1), info.max_level);  // never finer than the wall's own
  EXPECT_EQ(CarriedLevel(info, 2, 4), info.max_level - 1);
  EXPECT_EQ(CarriedLevel(info, 2, 5), info.max_level - 2);  // 8 mm/px: 4 would be finer than 5
  EXPECT_EQ(CarriedLevel(info, 2, 1e9), 0);
}

TEST(ReportPyramid, CutCopyIsACompletePyramidOfTheCoarserImage) {
  io::testing::TempDir temp;
  const cv::Mat image = Pattern();
  io::DeepZoomOptions o;
  o.format = "png";  // lossless, so pixels compare exactly
  o.tile_px = 128;
  io::WriteDeepZoom(temp / "full", image, o);
  const io::DeepZoomInfo full = io::ReadDeepZoomInfo(temp / "full.dzi");
  const int level = full.max_level - 2;
  const std::size_t tiles = CopyDeepZoomLevels(full, level, temp / "cut", {});
  const io::DeepZoomInfo cut = io::ReadDeepZoomInfo(temp / "cut.dzi");
  EXPECT_EQ(cut.max_level, level);
  EXPECT_EQ(cut.width, 250);   // ceil(1000 / 4)
  EXPECT_EQ(cut.height, 108);  // ceil(430 / 4)
  std::size_t expected = 0;
  for (int l = 0; l <= level; ++l) {
    const Eigen::Vector2i s = cut.LevelSize(l);
    EXPECT_EQ(s, full.LevelSize(l)) << "level " << l;
    expected += static_cast<std::size_t>(((s.x() + 127) / 128) * ((s.y() + 127) / 128));
  }
  EXPECT_EQ(tiles, expected);
  EXPECT_FALSE(std::filesystem::exists(temp / ("cut_files/" + std::to_string(level + 1))));
  // The cut's finest level, assembled, is the full pyramid's same level.
  const cv::Rect all(0, 0, cut.width, cut.height);
  const cv::Mat a = DeepZoomRegion(cut, level, all), b = DeepZoomRegion(full, level, all);
  ASSERT_EQ(a.size(), cv::Size(250, 108));
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
}

TEST(ReportPyramid, RegionFromTilesIsTheImagesPixels) {
  io::testing::TempDir temp;
  const cv::Mat image = Pattern();
  io::DeepZoomOptions o;
  o.format = "png";
  o.tile_px = 100;
  o.overlap = 2;
  io::WriteDeepZoom(temp / "w", image, o);
  const io::DeepZoomInfo info = io::ReadDeepZoomInfo(temp / "w.dzi");
  const cv::Rect r(95, 190, 333, 121);  // across tile borders
  EXPECT_EQ(cv::norm(DeepZoomRegion(info, info.max_level, r), image(r), cv::NORM_INF), 0);
  // Clipped to the image at its edge.
  EXPECT_EQ(DeepZoomRegion(info, info.max_level, {900, 400, 300, 100}).size(), cv::Size(100, 30));
  EXPECT_EQ(LevelForPixels(info, {0, 0, 1000, 430}, 250), info.max_level - 2);
}

}  // namespace
}  // namespace flue::pipeline
