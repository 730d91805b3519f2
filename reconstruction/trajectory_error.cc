#include "reconstruction/trajectory_error.h"

#include <algorithm>
#include <cmath>

#include "io/error.h"

namespace flue::recon {

TrajectoryError AbsoluteTrajectoryError(const std::vector<Eigen::Vector3d>& estimate,
                                        const std::vector<Eigen::Vector3d>& truth) {
  if (estimate.size() != truth.size() || estimate.size() < 3)
    throw InputError("trajectory error needs at least three matching positions");
  const auto n = static_cast<Eigen::Index>(estimate.size());
  Eigen::Matrix3Xd a(3, n), b(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    a.col(i) = estimate[static_cast<std::size_t>(i)];
    b.col(i) = truth[static_cast<std::size_t>(i)];
  }
  TrajectoryError e;
  e.poses = estimate.size();
  // Umeyama without scale is Horn's absolute orientation.
  e.truth_from_estimate.matrix() = Eigen::umeyama(a, b, false);
  double sum = 0, sum2 = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = (e.truth_from_estimate * a.col(i) - b.col(i)).norm();
    sum += d;
    sum2 += d * d;
    e.max_m = std::max(e.max_m, d);
  }
  e.mean_m = sum / static_cast<double>(n);
  e.rmse_m = std::sqrt(sum2 / static_cast<double>(n));
  return e;
}

}  // namespace flue::recon
