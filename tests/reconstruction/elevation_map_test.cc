// The robot-centric elevation map: its circular buffer, Bayesian update and resolution
// switching on small synthetic inputs, then the whole mapping loop (depth filter,
// regularisation, map) on rendered flights of the down camera over the floors of
// simulation/floor_scene.h. Metric: height error = map height - the rendered height field
// at the cell's centre (FloorSceneRenderer::RasterHeight), RMS over the observed cells.

#include "reconstruction/elevation_map.h"

#include <algorithm>
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "io/error.h"
#include "reconstruction/elevation_mapper.h"
#include "simulation/floor_scene.h"
#include "simulation/floor_scene_renderer.h"
#include "simulation/floor_tags.h"
#include "simulation/rig.h"

namespace flue::recon {
namespace {

ElevationMapOptions SmallMap() {
  ElevationMapOptions o;
  o.cells = 10;
  o.resolution_m = 0.1;
  return o;
}

double HeightAt(const ElevationMap& map, const Eigen::Vector2d& xy) {
  const io::ElevationGrid g = map.ToGrid();
  const Eigen::Vector2i c = g.CellOf(xy);
  if (!g.Contains(c.x(), c.y())) return NAN;
  return g.height_m[g.Index(c.x(), c.y())];
}

TEST(ElevationMap, BayesianUpdateIsTheProductOfGaussians) {
  ElevationMap map(SmallMap(), Eigen::Vector2d::Zero());
  ASSERT_TRUE(map.Fuse({0.05, 0.05}, 1.0, 0.04));
  ASSERT_TRUE(map.Fuse({0.06, 0.02}, 2.0, 0.01));
  const io::ElevationGrid g = map.ToGrid();
  const Eigen::Vector2i c = g.CellOf({0.05, 0.05});
  EXPECT_NEAR(g.height_m[g.Index(c.x(), c.y())], (0.01 * 1.0 + 0.04 * 2.0) / 0.05, 1e-6);
  EXPECT_NEAR(g.variance_m2[g.Index(c.x(), c.y())], 0.04 * 0.01 / 0.05, 1e-7);
  EXPECT_EQ(g.observations[g.Index(c.x(), c.y())], 2);
  EXPECT_EQ(g.MeasuredCount(), 1u);
  EXPECT_FALSE(map.Fuse({0.6, 0}, 1.0, 0.01));  // outside the 1 m window
}

TEST(ElevationMap, MovingKeepsCellsInTheWorldAndClearsThoseThatLeave) {
  ElevationMap map(SmallMap(), Eigen::Vector2d::Zero());
  for (int j = 0; j < 10; ++j) {
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector2d p = map.origin_m() + 0.1 * Eigen::Vector2d(i + 0.5, j + 0.5);
      map.Fuse(p, 10 * p.x() + p.y(), 0.01);
    }
  }
  map.Move({0.32, -0.21});  // 3 cells +x, 2 cells -y
  EXPECT_NEAR(map.origin_m().x(), -0.2, 1e-12);
  EXPECT_NEAR(map.origin_m().y(), -0.7, 1e-12);
  const io::ElevationGrid g = map.ToGrid();
  int kept = 0;
  for (int j = 0; j < 10; ++j) {
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector2d p = g.CentreOf(i, j);
      const bool was_inside = p.x() > -0.5 && p.x() < 0.5 && p.y() > -0.5 && p.y() < 0.5;
      EXPECT_EQ(g.Measured(i, j), was_inside) << i << " " << j;
      if (!g.Measured(i, j)) continue;
      EXPECT_NEAR(g.height_m[g.Index(i, j)], 10 * p.x() + p.y(), 1e-5);
      ++kept;
    }
  }
  EXPECT_EQ(kept, 7 * 8);
  // Back again: the cells that left stay cleared.
  map.Move({0, 0});
  EXPECT_TRUE(std::isnan(HeightAt(map, {-0.35, 0.05})));
  EXPECT_NEAR(HeightAt(map, {0.15, 0.05}), 1.55, 1e-5);
  map.Move({50, 50});  // far away: everything cleared
  EXPECT_EQ(map.ToGrid().MeasuredCount(), 0u);
}

TEST(ElevationMap, ResolutionFollowsTheHeightWithHysteresis) {
  ElevationMapOptions o = SmallMap();
  o.resolution_m = 0.04;
  ElevationMap map(o, Eigen::Vector2d::Zero());
  map.Fuse({0.01, 0.01}, 1.0, 0.01);
  map.Fuse({0.05, 0.01}, 3.0, 0.01);
  const double f = 450;
  // s_opt = z 8 / f: 0.04 m at 2.25 m. Doubles at s_opt = 1.8 s (z = 4.05 m).
  EXPECT_FALSE(map.AdaptResolution(4.0, f));
  EXPECT_TRUE(map.AdaptResolution(4.1, f));
  EXPECT_NEAR(map.resolution_m(), 0.08, 1e-12);
  EXPECT_NEAR(HeightAt(map, {0.03, 0.01}), 2.0, 1e-5);  // the two cells' mean
  // Halves at s_opt = s / 1.8 (z = 2.5 m), not before.
  EXPECT_FALSE(map.AdaptResolution(2.6, f));
  EXPECT_TRUE(map.AdaptResolution(2.4, f));
  EXPECT_NEAR(map.resolution_m(), 0.04, 1e-12);
  EXPECT_NEAR(HeightAt(map, {0.01, 0.01}), 2.0, 1e-5);
}

TEST(ElevationMap, VarianceFromTheProjectionJacobian) {
  ElevationMapOptions o = SmallMap();
  o.cells = 200;
  o.resolution_m = 0.05;
  ElevationMap map(o, Eigen::Vector2d::Zero());
  const io::Camera camera(5, 5, {5, 5, 2, 2});
  // A camera 2 m up, looking down at 45 degrees: a depth variance s2 gives a height
  // variance cos^2(45) s2 on the optical axis.
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
  world_from_cam.linear() = (Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  world_from_cam.translation() = Eigen::Vector3d(0, 0, 2);
  cv::Mat depth(5, 5, CV_32F, cv::Scalar(NAN)), sigma2(5, 5, CV_32F, cv::Scalar(0.01));
  depth.at<float>(2, 2) = static_cast<float>(2 * std::sqrt(2.0));
  const ElevationUpdateSummary s = map.Update(depth, sigma2, RayTable(camera), world_from_cam);
  EXPECT_EQ(s.fused, 1);
  const io::ElevationGrid g = map.ToGrid();
  for (std::size_t k = 0; k < g.height_m.size(); ++k) {
    if (std::isnan(g.height_m[k])) continue;
    EXPECT_NEAR(g.height_m[k], 0.0, 1e-5);
    EXPECT_NEAR(g.variance_m2[k], 0.5 * 0.01, 1e-6);
  }
}

TEST(ElevationMap, BadOptionsAreRefused) {
  ElevationMapOptions o;
  o.alpha_up = 1;
  EXPECT_FALSE(o.Check().empty());
  EXPECT_THROW(ElevationMap(o, Eigen::Vector2d::Zero()), flue::InputError);
  ElevationMapperOptions m;
  m.map.block_px = 4;
  EXPECT_FALSE(m.Check().empty());
}

struct FlightResult {
  double rms_m = NAN;
  std::size_t observed = 0, in_scene = 0;
  std::size_t on_drops = 0;  // observed, but on a drop of more than kDropM: counted apart
  int references = 0;
};

// A cell whose 3 x 3 samples (centre, edges, corners) span more than this (the wall's foot, the
// hopper's rim) holds two surfaces, and no single height is its truth: such cells are counted
// apart.
constexpr double kDropM = 0.5;
bool OnADrop(const sim::FloorSceneRenderer& renderer, const Eigen::Vector2d& c, double cell_m) {
  double lo = INFINITY, hi = -INFINITY;
  for (int dj = -1; dj <= 1; ++dj) {
    for (int di = -1; di <= 1; ++di) {
      const double h = renderer.RasterHeight(c.x() + di * cell_m / 2, c.y() + dj * cell_m / 2);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
  }
  return hi - lo > kDropM;
}

// A hover at 2 m over the floor's datum with a slow sideways drift (3 cm a frame at 10 Hz).
FlightResult Fly(const sim::FloorSceneOptions& scene_options, std::uint64_t seed, int frames) {
  const sim::FloorScene scene(scene_options, seed);
  const io::CameraCalibration cam =
      sim::DownCamera(sim::FloorTagOptions{}, 10, sim::SimulatedRig({}).back());
  sim::FloorRenderOptions render;
  render.supersample = 1;  // fast; the lens blur of real optics is not needed here
  const sim::FloorSceneRenderer renderer(scene, cam.camera, render);
  ElevationMapperOptions o;
  ElevationMapper mapper(cam.camera, o);
  for (int i = 0; i < frames; ++i) {
    Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
    world_from_body.linear() =
        Eigen::AngleAxisd(0.2 + 0.005 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    world_from_body.translation() =
        Eigen::Vector3d(-0.45 + 0.03 * i, -0.1 + 0.01 * i, scene_options.floor_z_m + 2.1);
    const Eigen::Isometry3d world_from_cam = world_from_body * cam.cam_from_body.inverse();
    mapper.AddFrame(i, renderer.Render(world_from_cam, true, seed * 1000 + i), world_from_cam);
  }
  mapper.Finish();
  const io::ElevationGrid g = mapper.map().ToGrid();
  FlightResult r;
  r.references = mapper.references();
  double sum2 = 0;
  std::vector<double> errors;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const Eigen::Vector2d c = g.CentreOf(i, j);
      if (std::abs(c.x()) >= scene.half_size_m() || std::abs(c.y()) >= scene.half_size_m())
        continue;
      ++r.in_scene;
      if (!g.Measured(i, j)) continue;
      ++r.observed;
      if (OnADrop(renderer, c, g.cell_m)) {
        ++r.on_drops;
        continue;
      }
      const double e = g.height_m[g.Index(i, j)] - renderer.RasterHeight(c.x(), c.y());
      sum2 += e * e;
      errors.push_back(std::abs(e));
    }
  }
  r.rms_m = std::sqrt(sum2 / std::max<std::size_t>(errors.size(), 1));
  std::sort(errors.begin(), errors.end());
  if (!errors.empty()) {
    std::cout << "  |error| median " << errors[errors.size() / 2] * 100 << " cm, p90 "
              << errors[errors.size() * 9 / 10] * 100 << " cm, p99 "
              << errors[errors.size() * 99 / 100] * 100 << " cm, max " << errors.back() * 100
              << " cm\n";
  }
  std::cout << sim::FloorKindName(scene_options.kind) << " seed " << seed
            << (scene_options.textureless ? " textureless" : "") << " light " << scene_options.light
            << ", " << frames << " frames at 2 m, " << r.references << " references: " << r.observed
            << " of " << r.in_scene << " cells observed ("
            << 100.0 * r.observed / std::max<std::size_t>(r.in_scene, 1) << " %; " << r.on_drops
            << " of them on drops > " << kDropM << " m, apart), cell " << g.cell_m * 100
            << " cm, height error RMS " << r.rms_m * 100 << " cm\n";
  return r;
}

TEST(ElevationMapping, ChimneyFloorAt2m) {
  sim::FloorSceneOptions o;
  o.kind = sim::FloorKind::kChimney;
  const FlightResult r = Fly(o, 1, 24);
  EXPECT_LE(r.rms_m, 0.02);
  EXPECT_GT(r.observed, r.in_scene / 10);
}

TEST(ElevationMapping, YardAt2m) {
  sim::FloorSceneOptions o;
  o.kind = sim::FloorKind::kYard;
  const FlightResult r = Fly(o, 2, 24);
  EXPECT_LE(r.rms_m, 0.02);
  EXPECT_GT(r.observed, r.in_scene / 10);
}

// Little texture (no grain, no stains: only the objects' edges and the LED's fall-off):
// fewer cells, still right where measured.
TEST(ElevationMapping, TexturelessChimneyFloor) {
  sim::FloorSceneOptions o;
  o.kind = sim::FloorKind::kChimney;
  o.textureless = true;
  const FlightResult r = Fly(o, 3, 24);
  EXPECT_LE(r.rms_m, 0.02);
  EXPECT_GT(r.observed, 50u);  // 210 cells, 1.5 % (15.6 % with texture)
}

// 30 % of the light: the sensor's noise swamps most of the floor.
TEST(ElevationMapping, LowLightChimneyFloor) {
  sim::FloorSceneOptions o;
  o.kind = sim::FloorKind::kChimney;
  o.light = 0.3;
  const FlightResult r = Fly(o, 3, 24);
  EXPECT_LE(r.rms_m, 0.02);
  EXPECT_GT(r.observed, 20u);  // 78 cells, 0.6 %
}

}  // namespace
}  // namespace flue::recon
