#pragma once

// Absolute trajectory error after Horn's closed-form rigid alignment (rotation
// and translation, no scale: flue's scale comes from the stereo baseline).

#include <vector>

#include <Eigen/Geometry>

namespace flue::recon {

struct TrajectoryError {
  double rmse_m = 0, mean_m = 0, max_m = 0;
  std::size_t poses = 0;
  Eigen::Isometry3d truth_from_estimate = Eigen::Isometry3d::Identity();
};

// `estimate[i]` and `truth[i]` are positions of the same instant. Throws
// flue::InputError for fewer than three pairs or different lengths.
TrajectoryError AbsoluteTrajectoryError(const std::vector<Eigen::Vector3d>& estimate,
                                        const std::vector<Eigen::Vector3d>& truth);

}  // namespace flue::recon
