#pragma once

// What planning/landing_spot.cc and planning/landing_shiftbox.cc share; not a public API.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/elevation_grid.h"
#include "planning/landing_spot.h"

namespace flue::plan::internal {

// 1 where a cell has a finite height whose std dev is at most max_sigma_m.
std::vector<std::uint8_t> UsableCells(const io::ElevationGrid& grid, double max_sigma_m);
// Unusable cells that are gaps (at least 6 of their 8 neighbours usable): 1; the rest of the
// unusable cells (unmeasured regions, the map's edge around them) are 2; usable cells 0.
std::vector<std::uint8_t> ClassifyUnusable(const io::ElevationGrid& grid,
                                           const std::vector<std::uint8_t>& usable);
// options.near_m, or the map's centre when it is NaN.
Eigen::Vector2d NearPoint(const io::ElevationGrid& grid, const LandingOptions& options);
// "0.25 m"
std::string Metres(double m);

// The 2024 shift-box method (see landing_spot.h); fills `result` but its timing and spot_m.
void ShiftBoxSpot(const io::ElevationGrid& grid, const std::vector<std::uint8_t>& usable,
                  const LandingOptions& options, LandingResult* result);

}  // namespace flue::plan::internal
