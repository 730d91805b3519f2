// flue elevation's job on a simulated floor flight (flue simulate --floor): the written
// map (io/elevation_grid.h's files) against the flight's ground_truth/height. Metric: the
// map's height minus the true height map's cell under the map cell's centre, RMS over the
// observed cells whose truth is finite (not the wall, not the hopper's opening) and flat
// within the map cell (its 3 x 3 true cells span at most 0.5 m). Both maps: Forster 2015's
// and the 2024 method's octree resampled to the same window.

#include "pipeline/elevation_job.h"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "io/elevation_grid.h"
#include "io/error.h"
#include "simulation/floor_flight.h"
#include "tests/support/flight_fixture.h"

namespace flue::pipeline {
namespace {

using io::testing::TempDir;

struct Accuracy {
  double rms_m = NAN;
  int n = 0, apart = 0;
  std::string Describe(const io::ElevationGrid& g) const {
    return std::to_string(n + apart) + " of " + std::to_string(g.width * g.height) + " cells of " +
           std::to_string(g.cell_m * 100) + " cm measured, " + std::to_string(apart) +
           " on the wall, the opening or drops, apart; height error RMS " +
           std::to_string(rms_m * 100) + " cm over " + std::to_string(n) + " cells";
  }
};

Accuracy Compare(const io::ElevationGrid& map, const io::ElevationGrid& truth) {
  Accuracy a;
  double sum2 = 0;
  const auto true_height = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2i t = truth.CellOf(p);
    return truth.Contains(t.x(), t.y()) ? truth.height_m[truth.Index(t.x(), t.y())] : NAN;
  };
  for (int j = 0; j < map.height; ++j) {
    for (int i = 0; i < map.width; ++i) {
      if (!map.Measured(i, j)) continue;
      const Eigen::Vector2d c = map.CentreOf(i, j);
      double lo = INFINITY, hi = -INFINITY;
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          const double h = true_height(c + 0.5 * map.cell_m * Eigen::Vector2d(di, dj));
          lo = std::min(lo, h);
          hi = std::max(hi, h);
        }
      }
      const double h = true_height(c);
      if (!std::isfinite(h) || !std::isfinite(lo) || !std::isfinite(hi) || hi - lo > 0.5) {
        ++a.apart;
        continue;
      }
      sum2 += std::pow(map.height_m[map.Index(i, j)] - h, 2);
      ++a.n;
    }
  }
  a.rms_m = std::sqrt(sum2 / std::max(a.n, 1));
  return a;
}

TEST(ElevationJob, FloorFlightMapAgainstTheTruth) {
  const TempDir temp;
  sim::FloorFlightOptions f;
  f.scene.kind = sim::FloorKind::kChimney;
  f.seed = 5;
  f.out_dir = temp / "flight";
  f.frames = 30;
  f.supersample = 1;  // fast
  sim::SimulateFloorFlight(f);
  ElevationOptions o;
  o.flight_dir = f.out_dir;
  o.out_dir = temp / "elevation";
  o.mapper.octree = true;
  const ElevationSummary s = RunElevation(o);
  EXPECT_EQ(s.frames, 30);
  EXPECT_GE(s.fused, 1);
  for (const char* name : {"height.tif", "variance.tif", "observations.tif", "elevation.json",
                           "elevation.png", "timings.csv", "summary.json", "octree/height.tif"}) {
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(o.out_dir) / name)) << name;
  }
  const io::ElevationGrid truth = io::ReadElevationGrid(temp / "flight/ground_truth/height");
  const io::ElevationGrid map = io::ReadElevationGrid(o.out_dir);
  EXPECT_EQ(map.MeasuredCount(), s.measured_cells);
  const Accuracy forster = Compare(map, truth);
  const Accuracy octree = Compare(io::ReadElevationGrid(temp / "elevation/octree"), truth);
  std::cout << "chimney floor seed 5, 30 frames at 2 m: " << s.references << " references, "
            << s.fused << " fused; depth filter " << s.filter_ms_median << " ms a frame, octree "
            << s.octree_ms_median << " ms a depth map\n"
            << "  forster2015: " << forster.Describe(map)
            << "\n  octree2024 (2 cm leaves): " << octree.Describe(map) << "\n";
  EXPECT_GT(forster.n, 500);
  EXPECT_LE(forster.rms_m, 0.02);
  EXPECT_GT(octree.n, 500);
  EXPECT_LE(octree.rms_m, 0.02);  // 1.66 cm: the leaves' tops quantise the height to 2 cm
}

TEST(ElevationJob, MissingCameraIsNamed) {
  const TempDir temp;
  ElevationOptions o;
  o.flight_dir = temp / "nothing";
  o.out_dir = temp / "out";
  try {
    RunElevation(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camchain.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flue::pipeline
