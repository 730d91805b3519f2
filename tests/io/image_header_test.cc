#include "io/image_header.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

using testing::TempDir;

TEST(ImageHeader, ReadsSizeAndChannelsWithoutDecoding) {
  TempDir dir;
  cv::imwrite(dir / "c.png", cv::Mat(30, 40, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::imwrite(dir / "g.png", cv::Mat(7, 5, CV_16UC1, cv::Scalar(1000)));
  const auto colour = ReadImageHeader(dir / "c.png");
  ASSERT_TRUE(colour.header) << colour.error;
  EXPECT_EQ(colour.header->width, 40);
  EXPECT_EQ(colour.header->height, 30);
  EXPECT_EQ(colour.header->channels, 3);
  const auto grey = ReadImageHeader(dir / "g.png");
  ASSERT_TRUE(grey.header);
  EXPECT_EQ(grey.header->channels, 1);
  EXPECT_EQ(grey.header->bit_depth, 16);
}

TEST(ImageHeader, TruncatedEmptyForeignAndMissingFilesAreNamed) {
  TempDir dir;
  cv::imwrite(dir / "c.png", cv::Mat(30, 40, CV_8UC3, cv::Scalar(1, 2, 3)));
  const std::string png = testing::ReadFile(dir / "c.png");
  testing::WriteFile(dir / "truncated.png", png.substr(0, png.size() / 2));
  testing::WriteFile(dir / "empty.png", "");
  testing::WriteFile(dir / "text.png", "hello, this is not an image at all");
  EXPECT_EQ(ReadImageHeader(dir / "truncated.png").error,
            "truncated PNG: it does not end with an IEND chunk");
  EXPECT_EQ(ReadImageHeader(dir / "empty.png").error, "empty file");
  EXPECT_EQ(ReadImageHeader(dir / "text.png").error, "not a PNG file (bad signature)");
  EXPECT_EQ(ReadImageHeader(dir / "missing.png").error, "missing or unreadable");
}

}  // namespace
}  // namespace flue::io
