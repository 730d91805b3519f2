#include "io/tiled_tiff.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <tiffio.h>

#include "io/error.h"
#include "io/tiled_tiff_reader.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

cv::Mat Pattern(int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      image.at<cv::Vec3b>(v, u) =
          cv::Vec3b(static_cast<uchar>(u % 256), static_cast<uchar>(v % 256),
                    static_cast<uchar>((u * 7 + v * 3) % 256));
    }
  }
  return image;
}

TEST(TiledTiff, PyramidalBigTiffReadsBackTileForTile) {
  testing::TempDir dir;
  const cv::Mat image = Pattern(1000, 700);
  TiledTiffOptions o;
  o.description = "flue wall image: 1.0 mm/px";
  int calls = 0;
  const TiledTiffSummary s = WriteTiledTiff(
      dir / "wall.tif", 1000, 700, CV_8UC3,
      [&](int tx, int ty) {
        ++calls;
        const cv::Rect r = cv::Rect(tx * 256, ty * 256, 256, 256) & cv::Rect(0, 0, 1000, 700);
        return image(r).clone();
      },
      o);
  EXPECT_EQ(calls, 4 * 3);  // each full-resolution tile asked for once
  EXPECT_EQ(s.levels, 3);   // 1000x700, 500x350, 250x175
  TIFF* tif = TIFFOpen((dir / "wall.tif").c_str(), "r");
  ASSERT_TRUE(tif);
  EXPECT_TRUE(TIFFIsBigEndian(tif) == 0);
  int directories = 0;
  std::vector<std::pair<uint32_t, uint32_t>> sizes;
  do {
    uint32_t w = 0, h = 0;
    TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w);
    TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h);
    sizes.emplace_back(w, h);
    ++directories;
  } while (TIFFReadDirectory(tif));
  EXPECT_EQ(directories, 3);
  EXPECT_EQ(sizes[1], std::make_pair(500u, 350u));
  EXPECT_EQ(sizes[2], std::make_pair(250u, 175u));
  // Level 0, tile (3, 2) (a padded edge tile), pixel by pixel, RGB in the file.
  TIFFSetDirectory(tif, 0);
  char* description = nullptr;
  ASSERT_TRUE(TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &description));
  EXPECT_STREQ(description, "flue wall image: 1.0 mm/px");
  std::vector<uint8_t> tile(TIFFTileSize(tif));
  ASSERT_GT(TIFFReadTile(tif, tile.data(), 768, 512, 0, 0), 0);
  for (int v = 0; v < 700 - 512; v += 17) {
    for (int u = 0; u < 1000 - 768; u += 13) {
      const cv::Vec3b bgr = image.at<cv::Vec3b>(512 + v, 768 + u);
      const uint8_t* rgb = &tile[static_cast<std::size_t>((v * 256 + u) * 3)];
      EXPECT_EQ(rgb[0], bgr[2]);
      EXPECT_EQ(rgb[1], bgr[1]);
      EXPECT_EQ(rgb[2], bgr[0]);
    }
  }
  // The 64-bit offsets mark a BigTIFF.
  TIFFClose(tif);
  const std::string head = testing::ReadFile(dir / "wall.tif").substr(0, 4);
  EXPECT_EQ(head, std::string("II\x2b\x00", 4));
}

TEST(TiledTiff, FloatLayerAndBadInput) {
  testing::TempDir dir;
  const TiledTiffSummary s =
      WriteTiledTiff(dir / "dev.tif", 300, 200, CV_32FC1,
                     [](int, int) { return cv::Mat(256, 256, CV_32FC1, cv::Scalar(-2.5)); }, {});
  EXPECT_EQ(s.levels, 2);
  TIFF* tif = TIFFOpen((dir / "dev.tif").c_str(), "r");
  ASSERT_TRUE(tif);
  uint16_t format = 0;
  TIFFGetField(tif, TIFFTAG_SAMPLEFORMAT, &format);
  EXPECT_EQ(format, SAMPLEFORMAT_IEEEFP);
  std::vector<float> tile(256 * 256);
  ASSERT_GT(TIFFReadTile(tif, tile.data(), 0, 0, 0, 0), 0);
  EXPECT_FLOAT_EQ(tile[10], -2.5f);
  TIFFClose(tif);
  EXPECT_THROW(
      WriteTiledTiff(dir / "x.tif", 300, 200, CV_16UC1, [](int, int) { return cv::Mat(); }, {}),
      InputError);
  EXPECT_THROW(WriteTiledTiff(dir / "y.tif", 300, 200, CV_8UC3,
                              [](int, int) { return cv::Mat(10, 10, CV_8UC3); }, {}),
               InputError);
}

// What WriteTiledTiff wrote, read back by region across tile borders, on each level.
TEST(TiledTiffReader, ReadsLevelsTilesAndRegions) {
  testing::TempDir dir;
  const cv::Mat image = Pattern(1000, 700);
  TiledTiffOptions o;
  o.description = "scale 2 mm/px";
  WriteTiledTiff(
      dir / "wall.tif", image.cols, image.rows, CV_8UC3,
      [&](int tx, int ty) {
        return image(cv::Rect(tx * 256, ty * 256, 256, 256) & cv::Rect(0, 0, 1000, 700)).clone();
      },
      o);
  TiledTiffReader reader(dir / "wall.tif");
  EXPECT_EQ(reader.levels(), 3);
  EXPECT_EQ(reader.LevelSize(1), cv::Size(500, 350));
  EXPECT_EQ(reader.tile_size(), cv::Size(256, 256));
  EXPECT_EQ(reader.type(), CV_8UC3);
  EXPECT_EQ(reader.description(), "scale 2 mm/px");
  const cv::Rect region(200, 250, 600, 400);
  EXPECT_EQ(cv::norm(reader.ReadRegion(0, region), image(region), cv::NORM_INF), 0);
  EXPECT_EQ(reader.ReadTile(0, 3, 2).size(), cv::Size(1000 - 768, 700 - 512));
  EXPECT_EQ(reader.ReadRegion(2, {0, 0, 250, 175}).size(), cv::Size(250, 175));
  EXPECT_THROW(reader.ReadTile(0, 4, 0), InputError);
  EXPECT_THROW(reader.ReadRegion(3, {0, 0, 1, 1}), InputError);
  testing::WriteFile(dir / "plain.tif", "not a tiff");
  EXPECT_THROW(TiledTiffReader(dir / "plain.tif"), InputError);
  EXPECT_THROW(TiledTiffReader(dir / "missing.tif"), InputError);
}

}  // namespace
}  // namespace flue::io
