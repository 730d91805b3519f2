#pragma once

// A flight of the down camera over a landing floor (simulation/floor_scene.h): a
// descent from start_height_m to hover_height_m above the floor's datum, then a hover,
// with a slow sideways drift throughout (a monocular depth filter needs the baseline),
// rendered by FloorSceneRenderer. Writes a flight folder that `flue elevation` reads:
//   camchain.yaml                 the simulated rig: cam0 and cam1 (no frames: the stereo pair
//                                 is not rendered here) and cam2 (sim::DownCamera)
//   mav0/cam2/{data/*.png, data.csv, sensor.yaml}
//   poses.csv, ground_truth/trajectory.csv   world_from_body (EuRoC CSV; the same true
//                                 poses: a floor flight has no onboard estimate of its own)
//   ground_truth/height/          the true height map (io/elevation_grid.h's files)
//   ground_truth/floor.json       the scene's objects and options

#include <cstdint>
#include <string>

#include "io/progress.h"
#include "simulation/floor_scene.h"

namespace flue::sim {

struct FloorFlightOptions {
  FloorSceneOptions scene;
  std::uint64_t seed = 1;
  std::string out_dir;            // created; must be new or empty
  int frames = 0;                 // 0: the descent and hover_s of hover
  double rate_hz = 10;            // (0, 100]
  double start_height_m = 2.0;    // above floor_z_m; > 0.5
  double hover_height_m = 2.0;    // <= start_height_m, > 0.5
  double descent_mps = 0.3;       // > 0
  double drift_mps = 0.3;         // sideways, along the body's yaw; >= 0
  double hover_s = 3.0;           // >= 0
  int width = 752, height = 480;  // cam2's image
  int supersample = 2;            // rays per pixel along each axis, [1, 8]
  double truth_cell_m = 0.02;     // the true height map's cell, > 0
  bool noise = true;
  ProgressCallback progress;  // stage "floor flight"

  std::string Check() const;  // empty when usable
};

struct FloorFlightSummary {
  int frames = 0;
  double duration_s = 0;
  int truth_cells = 0;
};

FloorFlightSummary SimulateFloorFlight(const FloorFlightOptions& options);

}  // namespace flue::sim
