#include "io/deep_zoom.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "flight_fixture.h"
#include "io/error.h"

namespace flue::io {
namespace {

namespace fs = std::filesystem;

TEST(DeepZoom, LevelsTilesOverlapAndDescriptor) {
  testing::TempDir dir;
  cv::Mat image(300, 600, CV_8UC3);
  cv::randu(image, 0, 255);
  DeepZoomOptions o;
  o.tile_px = 254;
  o.format = "png";  // lossless, to compare pixels
  const DeepZoomSummary s = WriteDeepZoom(dir / "wall", image, o);
  // max level = ceil(log2(600)) = 10; levels 10 .. 0.
  EXPECT_EQ(s.levels, 11);
  const std::string dzi = testing::ReadFile(dir / "wall.dzi");
  EXPECT_NE(dzi.find("TileSize=\"254\""), std::string::npos);
  EXPECT_NE(dzi.find("<Size Width=\"600\" Height=\"300\"/>"), std::string::npos);
  // Level 10 is full size: 3 x 2 tiles; the middle top tile overlaps both sides.
  EXPECT_TRUE(fs::exists(dir.path() / "wall_files/10/2_1.png"));
  EXPECT_FALSE(fs::exists(dir.path() / "wall_files/10/3_0.png"));
  const cv::Mat middle = cv::imread(dir / "wall_files/10/1_0.png");
  EXPECT_EQ(middle.cols, 254 + 2);
  EXPECT_EQ(middle.rows, 254 + 1);
  EXPECT_EQ(cv::norm(middle, image(cv::Rect(253, 0, 256, 255)), cv::NORM_INF), 0);
  // Level 0 is a single pixel.
  const cv::Mat top = cv::imread(dir / "wall_files/0/0_0.png");
  EXPECT_EQ(top.cols, 1);
  EXPECT_EQ(top.rows, 1);
  EXPECT_THROW(WriteDeepZoom(dir / "x", cv::Mat(10, 10, CV_32FC1), {}), InputError);
}

}  // namespace
}  // namespace flue::io
