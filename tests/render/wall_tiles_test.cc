#include "render/wall_tiles.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace flue::render {
namespace {

// Two triangles making a unit-coloured square, and one nearer triangle on top.
WallMesh Squares() {
  WallMesh mesh;
  mesh.uv_m = {{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}, {0.2, 0.2}, {0.8, 0.2}, {0.5, 0.8}};
  mesh.radial_m = {0, 0, 0, 0, -0.3f, -0.3f, -0.3f};
  for (int i = 0; i < 4; ++i) mesh.rgb.emplace_back(200, 100, 50);
  for (int i = 0; i < 3; ++i) mesh.rgb.emplace_back(10, 20, 30);
  mesh.value = {1, 1, 1, 1, 5, 5, 5};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}};
  return mesh;
}

TEST(WallImage, PixelCentresMapToTheirWallPoints) {
  const WallImage image = FitWallImage(2.0, -1.0, 3.0, 5.0);
  EXPECT_EQ(image.width_px, 400);
  EXPECT_EQ(image.height_px, 800);
  const Eigen::Vector2d top_left = image.UvFromPixel({0.5, 0.5});
  EXPECT_NEAR(top_left.x(), 0.0025, 1e-12);
  EXPECT_NEAR(top_left.y(), 2.9975, 1e-12);
  EXPECT_TRUE(image.PixelFromUv(image.UvFromPixel({17.25, 3.5}))
                  .isApprox(Eigen::Vector2d(17.25, 3.5), 1e-12));
}

TEST(TileBins, EveryCoveringFaceIsInItsTilesAndTilesAgreeWithTheWholeImage) {
  const WallMesh mesh = Squares();
  ASSERT_EQ(mesh.Check(), "");
  WallImage image = FitWallImage(1.0, 0.0, 1.0, 10.0);  // 100 x 100
  const TileGrid grid{30, 40, image.width_px, image.height_px};
  const TileBins bins(mesh, image, grid);
  EXPECT_EQ(grid.columns(), 4);
  EXPECT_EQ(grid.rows(), 3);
  EXPECT_EQ(grid.TileRect(3, 2), cv::Rect(90, 80, 10, 20));

  const std::vector<std::uint32_t> all = {0, 1, 2};
  const TileLayers whole =
      RasteriseTileCpu(TileVertices(mesh, all, image, {0, 0, 100, 100}), {100, 100});
  cv::Mat assembled(100, 100, CV_8UC3), values(100, 100, CV_32FC1);
  for (int r = 0; r < grid.rows(); ++r)
    for (int c = 0; c < grid.columns(); ++c) {
      const cv::Rect rect = grid.TileRect(c, r);
      const TileLayers tile =
          RasteriseTileCpu(TileVertices(mesh, bins.Faces(c, r), image, rect), rect.size());
      tile.colour.copyTo(assembled(rect));
      tile.value.copyTo(values(rect));
    }
  EXPECT_EQ(cv::norm(assembled, whole.colour, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(values, whole.value, cv::NORM_INF), 0);
  // The nearer triangle wins where it lies; the square shows elsewhere.
  EXPECT_EQ(whole.colour.at<cv::Vec3b>(50, 50), cv::Vec3b(30, 20, 10));
  EXPECT_EQ(whole.colour.at<cv::Vec3b>(95, 5), cv::Vec3b(50, 100, 200));
  EXPECT_FLOAT_EQ(whole.value.at<float>(50, 50), 5.0f);
  EXPECT_FLOAT_EQ(whole.value.at<float>(95, 5), 1.0f);
}

TEST(RasteriseTileCpu, InterpolatesAndLeavesHolesEmpty) {
  WallMesh mesh;
  mesh.uv_m = {{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}};
  mesh.radial_m = {0, 0, 0};
  mesh.rgb = {{0, 0, 0}, {255, 0, 0}, {0, 0, 255}};
  mesh.value = {0, 10, 20};
  mesh.faces = {{0, 1, 2}};
  const WallImage image = FitWallImage(1.0, 0.0, 1.0, 10.0);
  const TileLayers out =
      RasteriseTileCpu(TileVertices(mesh, {0}, image, {0, 0, 100, 100}), {100, 100});
  // Pixel (x 10, y 89) is at u 0.105, v 0.105.
  EXPECT_NEAR(out.value.at<float>(89, 10), 10 * 0.105 + 20 * 0.105, 1e-4);
  EXPECT_EQ(out.colour.at<cv::Vec3b>(89, 10)[2], std::lround(255 * 0.105));
  EXPECT_TRUE(std::isnan(out.value.at<float>(5, 95)));  // beyond the hypotenuse
  EXPECT_EQ(out.colour.at<cv::Vec3b>(5, 95), cv::Vec3b(0, 0, 0));
}

TEST(WallMesh, CheckNamesTheInconsistency) {
  WallMesh mesh = Squares();
  mesh.faces.emplace_back(0, 1, 9);
  EXPECT_EQ(mesh.Check(), "face index out of range");
  mesh = Squares();
  mesh.value.pop_back();
  EXPECT_EQ(mesh.Check(), "values do not match the vertices");
}

}  // namespace
}  // namespace flue::render
