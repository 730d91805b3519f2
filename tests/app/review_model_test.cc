#include "app/review/review_model.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/deep_zoom.h"
#include "io/error.h"
#include "tests/support/flight_fixture.h"
#include "tests/support/wall_truth.h"

namespace flue::review {
namespace {

using io::testing::TempDir;

TEST(ReviewModel, TilesCoverTheViewAtTheLevelTheZoomNeeds) {
  TempDir dir;
  cv::Mat image(600, 1000, CV_8UC3);
  cv::randu(image, 0, 255);
  io::DeepZoomOptions o;
  o.tile_px = 254;
  o.overlap = 1;
  o.format = "png";
  io::WriteDeepZoom(dir / "wall", image, o);
  const io::DeepZoomInfo dzi = io::ReadDeepZoomInfo(dir / "wall.dzi");
  EXPECT_EQ(dzi.max_level, 10);  // ceil(log2(1000))
  EXPECT_EQ(dzi.LevelSize(9), Eigen::Vector2i(500, 300));
  EXPECT_EQ(dzi.LevelSize(0), Eigen::Vector2i(1, 1));

  Viewport view;
  view.screen_px = {800, 500};
  view.Fit({1000, 600});
  EXPECT_NEAR(view.zoom, 0.8, 1e-12);
  EXPECT_EQ(LevelFor(dzi, view.zoom), 10);  // 0.8 needs the full level
  view.zoom = 0.5;
  EXPECT_EQ(LevelFor(dzi, view.zoom), 9);
  view.zoom = 0.3;
  EXPECT_EQ(LevelFor(dzi, view.zoom), 9);  // 0.25 would be too coarse
  EXPECT_EQ(LevelFor(dzi, 4.0), 10);       // zoomed in: the finest there is

  // Zoomed in on the image's middle: only the tiles under the screen, each
  // file exactly the size of its rectangle, and together covering the view.
  view.zoom = 2;
  view.centre = {500, 300};
  const std::vector<TileDraw> tiles = VisibleTiles(dzi, view);
  ASSERT_FALSE(tiles.empty());
  Eigen::AlignedBox2d covered;
  for (const TileDraw& t : tiles) {
    EXPECT_EQ(t.key.level, 10);
    const cv::Mat file = cv::imread(dzi.TilePath(t.key.level, t.key.col, t.key.row));
    ASSERT_FALSE(file.empty()) << dzi.TilePath(t.key.level, t.key.col, t.key.row);
    EXPECT_DOUBLE_EQ(t.image_rect.sizes().x(), file.cols);
    EXPECT_DOUBLE_EQ(t.image_rect.sizes().y(), file.rows);
    covered.extend(t.image_rect);
  }
  EXPECT_LE(tiles.size(), 4u);  // 400x250 image px from 254 px tiles
  EXPECT_TRUE(covered.contains(Eigen::Vector2d(300, 175)));
  EXPECT_TRUE(covered.contains(Eigen::Vector2d(700, 425)));
  // The whole image at level 9: every tile of that level, scaled by 2.
  view.Fit({1000, 600});
  view.zoom = 0.45;
  const std::vector<TileDraw> all = VisibleTiles(dzi, view);
  EXPECT_EQ(all.size(), 4u);  // 500x300 in 254 px tiles: 2x2
  EXPECT_DOUBLE_EQ(all.back().image_rect.max().x(), 1000);
  // Panned off the image: nothing.
  view.Pan({-5000, 0});
  EXPECT_TRUE(VisibleTiles(dzi, view).empty());
}

TEST(ReviewModel, ZoomKeepsThePointUnderTheCursor) {
  Viewport view;
  view.centre = {1234, 567};
  view.zoom = 0.37;
  const Eigen::Vector2d cursor(100, 700);
  const Eigen::Vector2d before = view.ImageAt(cursor);
  view.ZoomAbout(cursor, 2.5);
  EXPECT_LT((view.ImageAt(cursor) - before).norm(), 1e-9);
  EXPECT_NEAR(view.zoom, 0.925, 1e-12);
  view.Pan({10, -20});  // dragging right moves the image right
  EXPECT_LT((view.ScreenAt(before) - (cursor + Eigen::Vector2d(10, -20))).norm(), 1e-9);
}

TEST(ReviewModel, OrbitCameraLooksAtItsTargetWithTheAxisUp) {
  const io::WallImageGrid g = io::testing::TiltedWallGrid();
  OrbitCamera cam;
  cam.Frame(g);
  const Eigen::Vector2d screen(1280, 800);
  const auto centre = cam.ScreenAt(cam.target, screen);
  ASSERT_TRUE(centre);
  EXPECT_LT((*centre - screen / 2).norm(), 1e-6);
  // Up the axis is up the screen; the whole wall is in view.
  const auto higher = cam.ScreenAt(cam.target + cam.up, screen);
  ASSERT_TRUE(higher);
  EXPECT_LT(higher->y(), centre->y() - 10);
  for (const double u : {0.0, 4.0, 8.0, 12.0, 16.0})
    for (const double v : {g.v_min_m, g.v_max_m}) {
      const auto p = cam.ScreenAt(g.WorldPoint({u, v}), screen);
      ASSERT_TRUE(p);
      EXPECT_TRUE(p->x() > 0 && p->x() < screen.x() && p->y() > 0 && p->y() < screen.y())
          << u << " " << v << ": " << p->transpose();
    }
  // Behind the eye: nothing.
  EXPECT_FALSE(cam.ScreenAt(cam.Eye() + (cam.Eye() - cam.target), screen));
}

TEST(ReviewModel, PreviewMeshKeepsTheShapeWithFewerFaces) {
  // A 4 m x 2 m curved sheet of 200 x 100 x 2 faces.
  io::Mesh mesh;
  const int nx = 201, ny = 101;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double t = i * 0.02 / 2.0;
      mesh.vertices.emplace_back(2 * std::cos(t), 2 * std::sin(t), j * 0.02);
      mesh.colors.emplace_back(static_cast<std::uint8_t>(i % 256), 100, 50);
    }
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = j * nx + i;
      mesh.faces.emplace_back(a, a + 1, a + nx + 1);
      mesh.faces.emplace_back(a, a + nx + 1, a + nx);
    }
  double cell = 0;
  const io::Mesh small = PreviewMesh(mesh, 5000, &cell);
  EXPECT_LE(small.faces.size(), 5000u);
  EXPECT_GE(small.faces.size(), 1000u);
  EXPECT_EQ(small.colors.size(), small.vertices.size());
  EXPECT_TRUE(small.Check().empty()) << small.Check();
  EXPECT_GT(cell, 0.02);
  for (const Eigen::Vector3f& v : small.vertices) {  // still on the sheet
    EXPECT_NEAR(std::hypot(v.x(), v.y()), 2.0, cell);
    EXPECT_GE(v.z(), -1e-6);
    EXPECT_LE(v.z(), 2.0 + 1e-6);
  }
  EXPECT_EQ(PreviewMesh(mesh, 100000).faces.size(), mesh.faces.size());  // small enough already
}

// A point straight ahead of one camera on the mock-up flight: that frame (or
// a neighbour) is the best view, the point near its image centre, and the
// list is ordered and reprojects.
TEST(ReviewModel, TheBestSourceViewLooksStraightAtThePoint) {
  TempDir dir;
  const io::testing::SimulatedFlight sim =
      io::testing::SimulateMockup(dir / "flight", 320, 200, 24, "", false);
  const io::Dataset& flight = sim.flight;
  const std::size_t k = 12;
  const io::CameraStream& cam0 = flight.cameras[0];
  const Eigen::Isometry3d world_from_cam =
      flight.BodyPoseAtFrame(0, k).world_from_body * cam0.calibration.cam_from_body.inverse();
  const Eigen::Vector3d axis = world_from_cam.linear().col(2);
  const Eigen::Vector3d point = world_from_cam.translation() + 1.5 * axis;
  const std::vector<SourceView> views = ImagesSeeing(flight, point, -axis);
  ASSERT_GE(views.size(), 3u);
  EXPECT_EQ(views[0].camera, 0u);
  EXPECT_LE(std::abs(static_cast<int>(views[0].frame) - static_cast<int>(k)), 1);
  EXPECT_LT(views[0].angle_deg, 5);
  EXPECT_LT((views[0].pixel - Eigen::Vector2d(160, 100)).norm(), 30);
  for (std::size_t i = 1; i < views.size(); ++i) EXPECT_GE(views[i - 1].score, views[i].score);
  for (const SourceView& v : views) {
    const auto px =
        flight.cameras[v.camera].calibration.camera.Project(v.world_from_cam.inverse() * point);
    ASSERT_TRUE(px);
    EXPECT_LT((*px - v.pixel).norm(), 1e-9);
    EXPECT_TRUE(std::filesystem::exists(v.path)) << v.path;
  }
  // Seen from behind the wall: nobody.
  EXPECT_TRUE(ImagesSeeing(flight, point, axis).empty());
}

}  // namespace
}  // namespace flue::review
