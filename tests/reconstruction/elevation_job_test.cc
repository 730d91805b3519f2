// flue elevation's job on a simulated floor flight (flue simulate --floor): the written
// map (io/elevation_grid.h's files) against the flight's ground_truth/height. Metric: the
// map's height minus the true height map's cell under the map cell's centre, RMS over the
// observed cells whose truth is finite (not the wall, not the hopper's opening) and flat
// within the map cell (its 3 x 3 true cells span at most 0.5 m).

#include "pipeline/elevation_job.h"

#include <cmath>
#include <filesystem>
#include <iostream>

#include <gtest/gtest.h>

#include "io/elevation_grid.h"
#include "io/error.h"
#include "simulation/floor_flight.h"
#include "tests/support/flight_fixture.h"

namespace flue::pipeline {
namespace {

using io::testing::TempDir;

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
  const ElevationSummary s = RunElevation(o);
  EXPECT_EQ(s.frames, 30);
  EXPECT_GE(s.fused, 1);
  for (const char* name : {"height.tif", "variance.tif", "observations.tif", "elevation.json",
                           "elevation.png", "timings.csv", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(o.out_dir) / name)) << name;
  }
  const io::ElevationGrid map = io::ReadElevationGrid(o.out_dir);
  const io::ElevationGrid truth = io::ReadElevationGrid(temp / "flight/ground_truth/height");
  EXPECT_EQ(map.MeasuredCount(), s.measured_cells);
  double sum2 = 0;
  int n = 0, apart = 0;
  for (int j = 0; j < map.height; ++j) {
    for (int i = 0; i < map.width; ++i) {
      if (!map.Measured(i, j)) continue;
      const Eigen::Vector2d c = map.CentreOf(i, j);
      double lo = INFINITY, hi = -INFINITY;
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          const Eigen::Vector2i t = truth.CellOf(c + 0.5 * map.cell_m * Eigen::Vector2d(di, dj));
          const double h =
              truth.Contains(t.x(), t.y()) ? truth.height_m[truth.Index(t.x(), t.y())] : NAN;
          lo = std::min(lo, h);
          hi = std::max(hi, h);
        }
      }
      const Eigen::Vector2i t = truth.CellOf(c);
      const double h =
          truth.Contains(t.x(), t.y()) ? truth.height_m[truth.Index(t.x(), t.y())] : NAN;
      if (!std::isfinite(h) || !std::isfinite(lo) || !std::isfinite(hi) || hi - lo > 0.5) {
        ++apart;
        continue;
      }
      sum2 += std::pow(map.height_m[map.Index(i, j)] - h, 2);
      ++n;
    }
  }
  const double rms = std::sqrt(sum2 / std::max(n, 1));
  std::cout << "chimney floor seed 5, 30 frames at 2 m: " << s.references << " references, "
            << s.fused << " fused; " << s.measured_cells << " of " << s.cells << " cells of "
            << s.cell_m * 100 << " cm measured (" << 100.0 * s.measured_cells / s.cells << " %), "
            << apart << " on the wall, the opening or drops, apart; height error RMS " << rms * 100
            << " cm over " << n << " cells; depth filter " << s.filter_ms_median << " ms a frame\n";
  EXPECT_GT(n, 500);
  EXPECT_LE(rms, 0.02);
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
