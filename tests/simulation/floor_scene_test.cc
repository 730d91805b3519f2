// Floors to land on (issue 25): scene generation, ground-truth height map and safe mask,
// the down camera's view of a scene, and the elevation grid's files.

#include <cmath>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "io/elevation_grid.h"
#include "io/error.h"
#include "simulation/floor_scene.h"
#include "simulation/floor_scene_renderer.h"

namespace flue::sim {
namespace {

int CountSafe(const std::vector<std::uint8_t>& mask) {
  int n = 0;
  for (const auto m : mask) n += m;
  return n;
}

TEST(FloorScene, SameSeedSameSceneOtherSeedOther) {
  FloorSceneOptions o;
  const FloorScene a(o, 7), b(o, 7), c(o, 8);
  EXPECT_EQ(a.DescribeJson(), b.DescribeJson());
  EXPECT_NE(a.DescribeJson(), c.DescribeJson());
  EXPECT_DOUBLE_EQ(a.HeightAt(0.3, -0.2), b.HeightAt(0.3, -0.2));
}

TEST(FloorScene, ChimneyHasWallInletAndBricks) {
  FloorSceneOptions o;
  o.clutter = 2;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const FloorScene s(o, seed);
    int bricks = 0, inlets = 0, holes = 0;
    for (const FloorObject& ob : s.objects()) {
      bricks += ob.shape == FloorObject::Shape::kBox ? 1 : 0;
      inlets += ob.shape == FloorObject::Shape::kInlet ? 1 : 0;
      if (ob.shape == FloorObject::Shape::kHole) {
        ++holes;
        EXPECT_EQ(s.HeightAt(ob.centre_m.x(), ob.centre_m.y()), -std::numeric_limits<double>::infinity());
      }
      if (ob.shape == FloorObject::Shape::kBox &&
          std::isfinite(s.HeightAt(ob.centre_m.x(), ob.centre_m.y()))) {  // not in the hopper
        // A brick's top is at its height above the floor (unless something lies on it).
        EXPECT_GE(s.HeightAt(ob.centre_m.x(), ob.centre_m.y()), ob.height_m - 0.005);
      }
    }
    EXPECT_GE(bricks, 1);
    EXPECT_EQ(inlets, 1);
    EXPECT_LE(holes, 1);
    // The wall stands beyond the chimney's radius, the inlet's floor drops below the floor.
    EXPECT_NEAR(s.HeightAt(2.3, 0.0) - o.wall_height_m, 0, 0.01);
    const FloorObject& inlet = s.objects()[1];
    ASSERT_EQ(inlet.shape, FloorObject::Shape::kInlet);
    EXPECT_LT(s.HeightAt(inlet.centre_m.x(), inlet.centre_m.y()), -0.1);
  }
}

TEST(FloorScene, BareFloorIsSafeInsideAndUnsafeAtTheWall) {
  FloorSceneOptions o;
  o.clutter = 0;
  const FloorScene s(o, 3);
  const io::ElevationGrid truth = s.TrueHeightMap(0.05);
  EXPECT_EQ(truth.width, 100);
  SafetyCriteria c;
  const auto safe = TrueSafeMask(truth, c);
  // A cell 10 cm from the wall is never safe, nor the wall itself.
  const Eigen::Vector2i near_wall = truth.CellOf({o.chimney_radius_m - 0.1, 0});
  EXPECT_EQ(safe[truth.Index(near_wall.x(), near_wall.y())], 0);
  const Eigen::Vector2i in_wall = truth.CellOf({2.4, 2.4});
  EXPECT_EQ(truth.height_m[truth.Index(in_wall.x(), in_wall.y())],
            std::numeric_limits<float>::infinity());
  // Safe area: the disc shrunk by the footprint, less the hopper (and the wall's reach).
  const double disc = M_PI * std::pow(o.chimney_radius_m - c.radius_m, 2) / (0.05 * 0.05);
  EXPECT_GT(CountSafe(safe), 0.6 * disc);
  EXPECT_LT(CountSafe(safe), 1.05 * disc);
}

TEST(FloorScene, SafeMaskFollowsItsDefinition) {
  // A hand-made grid: flat, one 5 cm step, one tilted patch, one hole.
  io::ElevationGrid g = io::ElevationGrid::Unmeasured(60, 20, 0.05, {0, 0});
  for (int j = 0; j < 20; ++j) {
    for (int i = 0; i < 60; ++i) {
      const Eigen::Vector2d p = g.CentreOf(i, j);
      double h = 0;
      if (i >= 20 && i < 40) h = 0.35 * p.x();  // 19 degrees: too steep
      if (i >= 40) h = 0.05 * p.x();            // 3 degrees: fine
      if (i == 10 && j == 10) h = 0.04;         // a stone taller than 3 cm
      if (i == 50 && j == 3) h = -std::numeric_limits<float>::infinity();
      const std::size_t k = g.Index(i, j);
      g.height_m[k] = static_cast<float>(h);
      g.variance_m2[k] = 0;
      g.observations[k] = 1;
    }
  }
  SafetyCriteria c;
  c.radius_m = 0.15;  // 3 cells
  const auto safe = TrueSafeMask(g, c);
  EXPECT_EQ(safe[g.Index(5, 10)], 1);    // flat, stone 5 cells away
  EXPECT_EQ(safe[g.Index(12, 10)], 0);   // stone 2 cells away
  EXPECT_EQ(safe[g.Index(30, 10)], 0);   // too steep
  EXPECT_EQ(safe[g.Index(50, 12)], 1);   // gentle slope
  EXPECT_EQ(safe[g.Index(51, 5)], 0);    // the hole within reach
  EXPECT_EQ(safe[g.Index(5, 1)], 0);     // footprint off the map
  c.height_tol_m = 0.05;
  EXPECT_EQ(TrueSafeMask(g, c)[g.Index(12, 10)], 1);  // the stone is now tolerated
}

TEST(FloorScene, YardHasPadWallBoxesPipes) {
  FloorSceneOptions o;
  o.kind = FloorKind::kYard;
  int pads = 0, pipes = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const FloorScene s(o, seed);
    for (const FloorObject& ob : s.objects()) {
      pads += ob.shape == FloorObject::Shape::kPad ? 1 : 0;
      if (ob.shape == FloorObject::Shape::kPipe) {
        ++pipes;
        // A pipe's crown at its diameter above the ground (the roof's fall aside), or
        // something on top of it.
        EXPECT_GT(s.HeightAt(ob.centre_m.x(), ob.centre_m.y()), ob.height_m - 0.2);
      }
    }
  }
  EXPECT_GE(pads, 4);
  EXPECT_GE(pipes, 5);
}

TEST(FloorScene, OptionsAreChecked) {
  FloorSceneOptions o;
  o.chimney_radius_m = 3;  // wider than the scene
  EXPECT_THROW(FloorScene(o, 1), InputError);
  EXPECT_THROW(ParseFloorKind("moon"), InputError);
  SafetyCriteria c;
  c.radius_m = -1;
  EXPECT_FALSE(c.Check().empty());
}

io::Camera DownLooking() { return io::Camera(188, 120, {112.5, 112.5, 93.5, 59.5}); }

Eigen::Isometry3d LookingDownFrom(const Eigen::Vector3d& p) {
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
  world_from_cam.linear() << 0, -1, 0, -1, 0, 0, 0, 0, -1;  // z down
  world_from_cam.translation() = p;
  return world_from_cam;
}

TEST(FloorSceneRenderer, DepthMatchesTheHeightField) {
  FloorSceneOptions o;
  o.clutter = 2;
  const FloorScene scene(o, 11);
  FloorRenderOptions r;
  r.raster_m = 0.01;
  const FloorSceneRenderer renderer(scene, DownLooking(), r);
  const Eigen::Isometry3d world_from_cam = LookingDownFrom({0.1, -0.2, 2.0});
  const cv::Mat depth = renderer.RenderDepth(world_from_cam);
  const io::Camera cam = DownLooking();
  int checked = 0, agree = 0;
  for (int v = 0; v < depth.rows; v += 7) {
    for (int u = 0; u < depth.cols; u += 7) {
      const float z = depth.at<float>(v, u);
      if (std::isnan(z)) continue;
      const Eigen::Vector3d p = world_from_cam * (cam.Unproject(Eigen::Vector2d(u, v)) * z);
      const double h = scene.HeightAt(p.x(), p.y());
      if (!std::isfinite(h)) continue;  // the hopper: its bottom is only rendered
      ++checked;
      agree += std::abs(p.z() - h) < 0.01 ? 1 : 0;
    }
  }
  ASSERT_GT(checked, 300);
  // Steep flanks (brick edges, the wall) may disagree by the raster's width; most agree.
  EXPECT_GT(agree, 0.95 * checked);
}

TEST(FloorSceneRenderer, TextureAndLightVariants) {
  FloorSceneOptions o;
  o.clutter = 0;
  const auto render = [&](const FloorSceneOptions& opt) {
    const FloorScene scene(opt, 5);
    FloorRenderOptions r;
    r.raster_m = 0.01;
    return FloorSceneRenderer(scene, DownLooking(), r).Render(LookingDownFrom({0, 0, 1.5}), false, 1);
  };
  // Texture: what a 2 px blur takes away (the LED's fall-off and the hopper stay).
  const auto detail = [](const cv::Mat& image) {
    cv::Mat f, blurred;
    image.convertTo(f, CV_32F);
    cv::GaussianBlur(f, blurred, cv::Size(0, 0), 2.0);
    cv::Scalar mean, sd;
    cv::meanStdDev(f - blurred, mean, sd);
    return sd[0];
  };
  FloorSceneOptions bland = o;
  bland.textureless = true;
  EXPECT_GT(detail(render(o)), 3 * detail(render(bland)));
  FloorSceneOptions dark = o;
  dark.light = 0.1;
  EXPECT_LT(cv::mean(render(dark))[0], 0.25 * cv::mean(render(o))[0]);
}

TEST(ElevationGrid, RoundTripsThroughItsFiles) {
  const std::string dir = testing::TempDir() + "/flue_elevation_grid_rt";
  std::filesystem::remove_all(dir);
  io::ElevationGrid g = io::ElevationGrid::Unmeasured(7, 5, 0.04, {-1.0, 2.0});
  for (int j = 0; j < 5; ++j) {
    for (int i = 0; i < 7; ++i) {
      if ((i + j) % 3 == 0) continue;  // unmeasured
      g.height_m[g.Index(i, j)] = 0.01f * static_cast<float>(i + 10 * j);
      g.variance_m2[g.Index(i, j)] = 1e-4f;
      g.observations[g.Index(i, j)] = static_cast<float>(i);
    }
  }
  io::WriteElevationGrid(dir, g, R"({"source": "test"})");
  const io::ElevationGrid r = io::ReadElevationGrid(dir);
  EXPECT_EQ(r.width, 7);
  EXPECT_EQ(r.height, 5);
  EXPECT_DOUBLE_EQ(r.cell_m, 0.04);
  EXPECT_TRUE(r.origin_m.isApprox(Eigen::Vector2d(-1.0, 2.0)));
  EXPECT_EQ(r.MeasuredCount(), g.MeasuredCount());
  for (std::size_t k = 0; k < g.height_m.size(); ++k) {
    EXPECT_EQ(std::isnan(r.height_m[k]), std::isnan(g.height_m[k]));
    if (!std::isnan(g.height_m[k])) {
      EXPECT_EQ(r.height_m[k], g.height_m[k]);
    }
    EXPECT_EQ(r.observations[k], g.observations[k]);
  }
  // A lone TIFF with the json beside it, and one with neither: the cell size is asked for.
  EXPECT_EQ(io::ReadElevationGrid(dir + "/height.tif").width, 7);
  std::filesystem::remove(dir + "/elevation.json");
  EXPECT_THROW(io::ReadElevationGrid(dir + "/height.tif"), InputError);
  EXPECT_DOUBLE_EQ(io::ReadElevationGrid(dir + "/height.tif", 0.1).cell_m, 0.1);
  EXPECT_THROW(io::ReadElevationGrid(dir), InputError);
}

}  // namespace
}  // namespace flue::sim
