#pragma once

// How close a trajectory is to the truth: the ATE (RMSE of the positions after
// Horn's rigid alignment, reconstruction/trajectory_error.h) and the largest yaw
// error, taken WITHOUT alignment: the world is the chimney's, gravity-aligned, and
// the sources' absolute yaw is what the laser's misregistration gets wrong.

#include "io/trajectory.h"

namespace flue::fusion {

struct Accuracy {
  std::size_t poses = 0;  // poses of the estimate the truth covers
  double ate_rmse_m = 0, ate_max_m = 0;
  double yaw_rms_deg = 0, yaw_max_deg = 0;  // |yaw(estimate) - yaw(truth)|
  double yaw_max_at_s = 0;                  // seconds after the estimate's start
};

// Compares each pose of `estimate` with the truth interpolated at its time (truth rows
// at most max_gap_ns apart). Throws flue::InputError when fewer than three poses
// fall inside the truth.
Accuracy CompareWithTruth(const io::Trajectory& estimate, const io::Trajectory& truth,
                          std::int64_t max_gap_ns = 1'000'000'000);

}  // namespace flue::fusion
