#pragma once

// flue elevation: the down camera's frames of a flight through the depth filter and the
// robot-centric elevation map (reconstruction/elevation_mapper.h), frame by frame in
// time order as the vehicle would run it. Writes into out_dir:
//   height.tif, variance.tif, observations.tif, elevation.json   the map's window at the
//                 end (io/elevation_grid.h's contract; "method": "forster2015")
//   elevation.png  the heights coloured (turbo, from the lowest to the highest measured
//                 cell), north up; unmeasured cells black
//   timings.csv    one row per frame: what the filter did and how long each step took
//   summary.json   the counts and the timings' medians and maxima
//   octree/        with mapper.octree: the 2024 method's log-odds octree resampled to the same
//                  window (the same four files; "method": "octree2024")

#include <string>

#include "io/progress.h"
#include "reconstruction/elevation_mapper.h"

namespace flue::pipeline {

struct ElevationOptions {
  std::string flight_dir;       // EuRoC folder with camchain.yaml and mav0/<camera>
  std::string camera = "cam2";  // the down-looking camera
  std::string out_dir;          // created when missing
  std::string poses;            // world_from_body trajectory (EuRoC CSV or TUM); empty:
                                // FLIGHT/poses.csv
  recon::ElevationMapperOptions mapper;
  ProgressCallback progress;  // stage "elevation"

  std::string Check() const;  // empty when usable
};

struct ElevationSummary {
  int frames = 0;  // frames read
  int frames_without_pose = 0;
  int references = 0;  // reference frames of the depth filter
  int fused = 0;       // depth maps fused into the map
  std::size_t measured_cells = 0, cells = 0;
  double cell_m = 0;
  double filter_ms_median = 0, filter_ms_max = 0;                // depth-filter update per frame
  double regularization_ms_median = 0, elevation_ms_median = 0;  // per fused depth map
  double octree_ms_median = 0;  // per fused depth map, with mapper.octree
  std::size_t octree_measured_cells = 0;
  double seconds = 0;
};

// Throws flue::InputError (the file named) for a missing camera, frames or poses.
ElevationSummary RunElevation(const ElevationOptions& options);

}  // namespace flue::pipeline
