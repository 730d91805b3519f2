#include "fusion/imu_carry.h"

#include <algorithm>

#include "io/error.h"

namespace flue::fusion {

recon::ImuPreintegration PreintegrateWithSnapshots(
    const std::vector<io::ImuSample>& imu, std::int64_t t0, std::int64_t t1,
    const recon::PreintegrationOptions& options, const std::vector<std::int64_t>& times,
    const std::function<void(std::size_t, const recon::ImuPreintegration&)>& at,
    std::size_t* cursor) {
  if (imu.empty() || imu.front().t_ns > t0 || imu.back().t_ns < t1) {
    throw InputError("the IMU does not cover " + std::to_string(t0 * 1e-9) + " to " +
                     std::to_string(t1 * 1e-9) + " s");
  }
  recon::ImuPreintegration p(options);
  std::size_t& j = *cursor;  // the sample held at t
  while (j + 1 < imu.size() && imu[j + 1].t_ns <= t0) ++j;
  std::int64_t t = t0;
  std::size_t next = 0;
  while (true) {
    while (next < times.size() && times[next] <= t) at(next++, p);
    if (t >= t1) break;
    const std::int64_t sample_end = j + 1 < imu.size() ? imu[j + 1].t_ns : t1;
    const std::int64_t snapshot = next < times.size() ? times[next] : t1;
    const std::int64_t until = std::min({sample_end, snapshot, t1});
    if (until > t) p.Integrate(imu[j].gyro_rad_s, imu[j].accel_m_s2, (until - t) * 1e-9);
    t = until;
    if (t == sample_end && j + 1 < imu.size()) ++j;
  }
  return p;
}

Eigen::Isometry3d Carry(const SmootherState& s, const recon::ImuPreintegration& p,
                        const Eigen::Vector3d& g) {
  const double dt = p.dt_s();
  const Eigen::Matrix3d rot = s.rotation.normalized().toRotationMatrix();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rot * p.delta_rotation();
  pose.translation() = s.position + s.velocity * dt + 0.5 * g * dt * dt + rot * p.delta_p();
  return pose;
}

io::Trajectory DenseTrajectory(const FusionInput& input, const std::vector<SmootherState>& states,
                               const std::vector<std::int64_t>& times) {
  std::vector<io::StampedPose> out;
  out.reserve(times.size());
  if (input.imu.empty()) {
    const io::Trajectory sparse = ToTrajectory(states);
    for (const std::int64_t t : times) {
      const io::PoseSample s = sparse.At(t, INT64_MAX);
      if (s.status == io::PoseLookup::kOk) out.push_back({t, s.world_from_body});
    }
    return io::Trajectory(std::move(out));
  }
  std::size_t cursor = 0, next = 0;
  std::vector<std::int64_t> inside;
  std::vector<Eigen::Isometry3d> carried;
  for (std::size_t k = 0; k + 1 < states.size(); ++k) {
    const std::int64_t t0 = states[k].t_ns, t1 = states[k + 1].t_ns;
    const bool last = k + 2 == states.size();
    inside.clear();
    while (next < times.size() && (times[next] < t1 || (last && times[next] == t1)))
      inside.push_back(times[next++]);
    recon::PreintegrationOptions o;
    o.noise = input.imu_noise;
    o.bias.gyro_rad_s = states[k].bias.head<3>();
    o.bias.accel_m_s2 = states[k].bias.tail<3>();
    carried.assign(inside.size(), Eigen::Isometry3d::Identity());
    const recon::ImuPreintegration whole = PreintegrateWithSnapshots(
        input.imu, t0, t1, o, inside,
        [&](std::size_t i, const recon::ImuPreintegration& p) {
          carried[i] = Carry(states[k], p, input.gravity_in_world);
        },
        &cursor);
    // The carried pose at t1 against the next state: spread that correction.
    const Eigen::Isometry3d end = Carry(states[k], whole, input.gravity_in_world);
    const Eigen::Vector3d dp = states[k + 1].position - end.translation();
    const Eigen::Vector3d dr = recon::LogSO3(
        states[k + 1].rotation.normalized().toRotationMatrix() * end.linear().transpose());
    for (std::size_t i = 0; i < inside.size(); ++i) {
      const double a = static_cast<double>(inside[i] - t0) / static_cast<double>(t1 - t0);
      io::StampedPose pose{inside[i], carried[i]};
      pose.world_from_body.translation() += a * dp;
      pose.world_from_body.linear() = recon::ExpSO3(a * dr) * carried[i].linear();
      out.push_back(pose);
    }
  }
  return io::Trajectory(std::move(out));
}

}  // namespace flue::fusion
