#pragma once

// The chimney's axis from points on its wall: a cylinder or a cone (radius
// changing linearly along the axis) fitted robustly, so an octagonal or slightly
// oval section gives its mean radius and a ladder or a door does not pull it.
// A circle fit by RANSAC in the plane across the initial axis guess (world z,
// gravity-aligned) starts a Ceres least-squares refinement of all parameters
// with Cauchy loss.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/chimney_geometry.h"

namespace flue::recon {

struct AxisFitOptions {
  bool cone = false;  // fit a taper too
  Eigen::Vector3d axis_guess{0, 0, 1};
  int ransac_iterations = 300;
  double inlier_threshold_m = 0.05;  // RANSAC; also the Cauchy loss scale
  std::size_t max_points = 20000;    // evenly subsampled beyond this
  std::uint64_t seed = 1;

  std::string Check() const;
};

struct AxisFitSummary {
  std::size_t points_used = 0;
  double inlier_fraction = 0;  // within the threshold after refinement
  double rms_m = 0;            // of the inliers' radial residuals
  double seconds = 0;
};

// Throws flue::InputError for fewer than 20 points or points that fit no cylinder.
io::ChimneyAxis FitChimneyAxis(const std::vector<Eigen::Vector3d>& points,
                               const AxisFitOptions& options, AxisFitSummary* summary = nullptr);

}  // namespace flue::recon
