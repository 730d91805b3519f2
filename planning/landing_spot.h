#pragma once

// Where to land on an elevation map (io/elevation_grid.h), by the two published methods the
// issue compares (issue 25):
//
// Forster et al., ICRA 2015, sec. V: for every cell the cost C(i, j) = sum over the cells
// (u, v) within the vehicle's radius r of (h(u, v) - h(i, j))^2; a cell without a usable
// height (unmeasured, too uncertain) gets C_max, and so does a footprint off the map, over an
// unmeasured region, or with less than min_coverage of its cells usable (the sum then runs
// over the usable ones, scaled to the whole footprint). A "gap" is an unusable cell with at
// least 6 of its 8 neighbours usable; every other unusable cell belongs to an unmeasured
// region (a hole, a wall, the unseen); C_max = n (height_tol_m / 2)^2 for a footprint of n cells,
// i.e. a root-mean-square deviation from the centre of half the tolerance. The binary mask "safe" =
// C < C_max; a distance transform of the mask; the spot is the safe cell farthest from every
// unsafe cell (ties to the nearest to `near_m`), and it must be farther than landing_error_m
// from every unsafe cell (a vehicle lands within that of its target). One departure, where maps
// have scattered gaps: a gap whose footprint is covered is not an obstacle: it can never be the
// spot, but it does not push the spot away.
//
// Shift-box (landing-spot detection, 2024): RANSAC planes through the usable cells' centres
// (x, y, h) (up to max_planes, each taken out before the next; inliers within ransac_band_m,
// refitted by least squares); the ground is the plane with the most inliers among those whose
// normal is within max_slope_deg of the vertical, its cells those within height_tol_m of it; a
// square box of area >= box_area_factor x the footprint (pi r^2), an odd number of cells on a side,
// slides over every position whose usable cells are all ground inliers, at least box_coverage of
// them usable and the rest gaps, its centre usable; its flatness P_k = sum_i sum_j (Z_j - Z_i)^2
// over the box's cells (over the usable ones, scaled by (cells / usable)^2); the flattest box wins,
// boxes within tie_fraction of the flattest tie and the nearest to `near_m` wins.
//
// Plane (flue's own): Forster's search (footprints, C_max, coverage, gaps, the distance
// transform, the landing error) with each footprint's cost taken about its least-squares
// plane z = alpha x + beta y + gamma instead of its centre height, and a footprint unsafe
// where that plane is steeper than max_slope_deg or any usable cell lies further than
// height_tol_m from it. Forster's cost about the centre counts a flat slope's rise as
// roughness: on the simulated chimney floors it refused 11 % of the scenes with a safe area.
// This is the rule the simulator's truth calls safe (sim::TrueSafeMask), applied to the map.
//
// All three never put a spot on an unusable cell and answer "no safe spot" with the reason when
// there is none. Neither assumes anything of the map beyond the grid's contract.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/elevation_grid.h"

namespace flue::plan {

enum class LandingMethod { kForster, kShiftBox, kPlane };
// "forster", "shiftbox" or "plane"; flue::InputError for anything else.
LandingMethod ParseLandingMethod(const std::string& name);
std::string LandingMethodName(LandingMethod method);

struct LandingOptions {
  // The plane method by default: of the three, the one that found a truly safe spot in every
  // simulated scene with a safe area (tests/planning/landing_spot_test.cc).
  LandingMethod method = LandingMethod::kPlane;
  double radius_m = 0.25;        // the vehicle's footprint radius, (0, 10) m
  double height_tol_m = 0.03;    // Forster: largest RMS deviation; shift-box: RANSAC inlier band
  double max_sigma_m = 0.05;     // cells whose height std dev is larger count as unmeasured
  double min_coverage = 0.75;    // share of a footprint (a box) that must be usable, (0, 1]
  double max_slope_deg = 10;     // shift-box, plane: steepest ground plane; [0, 60)
  double landing_error_m = 0.1;  // Forster: how far from its target the vehicle may touch down
  // Ties to the nearest to this point (world x, y); NaN = the map's centre.
  Eigen::Vector2d near_m = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  // Shift-box only.
  int ransac_iterations = 200;  // most hypotheses per plane (fewer when 99.9 % sure)
  int ransac_sample = 256;      // cells scoring each hypothesis (all of them for the best)
  double ransac_band_m = 0.01;  // RANSAC's inlier distance (the ground band is height_tol_m)
  int max_planes = 3;
  double box_area_factor = 2.0;  // box area / footprint area, >= 1
  double box_coverage = 0.9;     // share of a box that must be usable, (0, 1]
  double tie_fraction = 0.02;    // boxes within this fraction of the flattest P_k tie
  std::uint64_t seed = 1;        // RANSAC's samples

  std::string Check() const;  // empty when usable
};

struct LandingResult {
  bool found = false;
  std::string reason;  // why there is no spot (empty when found)
  LandingMethod method = LandingMethod::kForster;
  Eigen::Vector3d spot_m = Eigen::Vector3d::Zero();  // world x, y and the map's height there
  Eigen::Vector2i cell = Eigen::Vector2i::Constant(-1);
  double cost = 0;         // Forster: C at the spot (m^2); shift-box: P_k of the box (m^2)
  double clearance_m = 0;  // Forster: distance to the nearest unsafe cell; shift-box: half side
  std::vector<std::uint8_t> safe_mask;  // per cell, 1 = a spot may be there (the method's own)
  std::vector<float> cost_map;          // per cell; NaN where the method gave no cost
  std::size_t usable_cells = 0;
  std::size_t safe_cells = 0;
  // Shift-box: the ground plane z = a x + b y + d and its inliers.
  Eigen::Vector3d ground_plane = Eigen::Vector3d::Zero();
  std::size_t ground_inliers = 0;
  double seconds = 0;
};

// Throws flue::InputError for bad options or a grid that fails its Check().
LandingResult FindLandingSpot(const io::ElevationGrid& grid, const LandingOptions& options);

// Exact squared Euclidean distance transform (Felzenszwalb and Huttenlocher 2012), in cells:
// for each cell the squared distance to the nearest cell with `seed` != 0; cells off the grid
// count as seeds when `border_is_seed`.
std::vector<double> SquaredDistanceTransform(const std::vector<std::uint8_t>& seed, int width,
                                             int height, bool border_is_seed);

}  // namespace flue::plan
