#include "fusion/accuracy.h"

#include <cmath>

#include "fusion/pose_source.h"
#include "io/error.h"
#include "reconstruction/trajectory_error.h"

namespace flue::fusion {

Accuracy CompareWithTruth(const io::Trajectory& estimate, const io::Trajectory& truth,
                          std::int64_t max_gap_ns) {
  std::vector<Eigen::Vector3d> a, b;
  Accuracy out;
  double yaw2 = 0;
  for (const io::StampedPose& p : estimate.poses()) {
    const io::PoseSample s = truth.At(p.t_ns, max_gap_ns);
    if (s.status != io::PoseLookup::kOk) continue;
    a.push_back(p.world_from_body.translation());
    b.push_back(s.world_from_body.translation());
    const double yaw = std::abs(WrapAngle(YawRad(p.world_from_body.linear()) -
                                          YawRad(s.world_from_body.linear()))) *
                       180 / M_PI;
    yaw2 += yaw * yaw;
    if (yaw > out.yaw_max_deg) {
      out.yaw_max_deg = yaw;
      out.yaw_max_at_s = (p.t_ns - estimate.start_ns()) * 1e-9;
    }
  }
  if (a.size() < 3) {
    throw InputError("the truth covers " + std::to_string(a.size()) +
                     " poses of the estimate; need three or more (a different clock?)");
  }
  const recon::TrajectoryError e = recon::AbsoluteTrajectoryError(a, b);
  out.poses = a.size();
  out.ate_rmse_m = e.rmse_m;
  out.ate_max_m = e.max_m;
  out.yaw_rms_deg = std::sqrt(yaw2 / static_cast<double>(a.size()));
  return out;
}

}  // namespace flue::fusion
