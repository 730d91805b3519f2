#pragma once

// flue landing: the landing spot on an elevation map (planning/landing_spot.h) and its files:
//   landing.json     found, the spot (world x, y, z; the map's frame), its cost and clearance,
//                    the method and its options, the reason when there is no safe spot, counts
//                    and timing
//   safe_mask.tif    the method's safe cells (float32, 1 / 0, the elevation layers' layout)
//   cost.tif         its cost per cell (float32; NaN where it gave none)
//   landing.png      the height map coloured, unusable cells black, the safe area tinted
//                    green, the footprint of the spot drawn (north up, one cell = scale px)
// A mission planner reads the spot back with ReadLandingSpot.

#include <string>

#include <Eigen/Core>

#include "planning/landing_spot.h"

namespace flue::pipeline {

struct LandingJobOptions {
  std::string input;  // an elevation map directory (io/elevation_grid.h) or a height TIFF
  double cell_m = 0;  // for a lone TIFF without elevation.json beside it
  std::string out_dir;
  plan::LandingOptions landing;
  int png_scale = 4;  // picture pixels per cell, [1, 16]

  std::string Check() const;  // empty when usable
};

// Reads the map, finds the spot, writes the files. "No safe spot" is a result, not an error;
// flue::InputError for a bad map or options, flue::IoError when writing fails.
plan::LandingResult RunLanding(const LandingJobOptions& options);

// The spot of a `flue landing` output (the directory or its landing.json); flue::InputError
// naming the file when it is missing or says there is no safe spot (with its reason).
Eigen::Vector3d ReadLandingSpot(const std::string& path);

}  // namespace flue::pipeline
