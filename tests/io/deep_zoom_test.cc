#include "io/deep_zoom.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/error.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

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

// A large image streamed: the source is asked for tile-sized regions only, and
// the next level down is the full level halved (checked on a smooth ramp).
TEST(DeepZoom, StreamsTheFullLevelByRegions) {
  testing::TempDir dir;
  const cv::Size size(3000, 1000);
  std::size_t calls = 0;
  int largest = 0;
  const RegionSource ramp = [&](const cv::Rect& r) {
    ++calls;
    largest = std::max(largest, r.area());
    cv::Mat tile(r.size(), CV_8UC1);
    for (int y = 0; y < r.height; ++y)
      for (int x = 0; x < r.width; ++x) tile.at<uchar>(y, x) = static_cast<uchar>((r.x + x) / 12);
    return tile;
  };
  DeepZoomOptions o;
  o.format = "png";
  std::size_t reports = 0;
  o.progress = [&](const Progress&) { return ++reports < 1000; };
  const DeepZoomSummary s = WriteDeepZoom(dir / "wall", size, CV_8UC1, ramp, o);
  EXPECT_EQ(calls, 12u * 4u);  // ceil(3000 / 254) x ceil(1000 / 254)
  EXPECT_LE(largest, 256 * 256);
  EXPECT_EQ(reports, 4u);   // one per row of tiles
  EXPECT_EQ(s.levels, 13);  // ceil(log2(3000)) = 12
  const cv::Mat half = cv::imread(dir / "wall_files/11/3_1.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(half.empty());
  // Level 11 pixel (x, y) averages level 12 columns 2x, 2x + 1.
  for (const int x : {1, 100, 200}) {
    const int global = 3 * 254 - 1 + x;
    EXPECT_NEAR(half.at<uchar>(5, x), (2 * global / 12 + (2 * global + 1) / 12) / 2.0, 0.51);
  }
  o.progress = [](const Progress&) { return false; };
  EXPECT_THROW(WriteDeepZoom(dir / "stop", size, CV_8UC1, ramp, o), Cancelled);
  o.progress = {};
  o.tile_px = 255;
  EXPECT_THROW(WriteDeepZoom(dir / "odd", size, CV_8UC1, ramp, o), InputError);
}

TEST(DeepZoom, AnImageWithoutSizeIsRefused) {
  TempDir dir;
  std::ofstream(dir / "bad.dzi") << "<Image TileSize='254' Overlap='1' Format='jpg'></Image>";
  try {
    io::ReadDeepZoomInfo(dir / "bad.dzi");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no valid Size Width"), std::string::npos) << e.what();
  }
  // Single quotes and another attribute order are the same format.
  std::ofstream(dir / "ok.dzi") << "<?xml version='1.0'?><Image Format='png' TileSize='512' "
                                   "Overlap='0' xmlns='http://schemas.microsoft.com/deepzoom/2008'>"
                                   "<Size Height='300' Width='700'/></Image>";
  const io::DeepZoomInfo d = io::ReadDeepZoomInfo(dir / "ok.dzi");
  EXPECT_EQ(d.width, 700);
  EXPECT_EQ(d.height, 300);
  EXPECT_EQ(d.tile_px, 512);
  EXPECT_EQ(d.format, "png");
}

}  // namespace
}  // namespace flue::io
