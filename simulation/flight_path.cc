#include "simulation/flight_path.h"

#include <cmath>

#include "io/error.h"
#include "simulation/noise.h"

namespace flue::sim {

HelixPath::HelixPath(const Chimney& chimney, const HelixOptions& options)
    : chimney_(chimney), options_(options) {
  const auto& p = chimney.params();
  if (!(options.standoff_m > 0.3 && options.standoff_m < chimney.InRadius(p.z_max_m) - 0.2)) {
    throw InputError("standoff " + std::to_string(options.standoff_m) +
                     " m leaves the drone no room in a chimney of inradius " +
                     std::to_string(chimney.InRadius(p.z_max_m)) + " m");
  }
  if (!(options.speed_mps > 0 && options.overlap >= 0 && options.overlap < 0.95)) {
    throw InputError("speed must be positive and overlap in [0, 0.95)");
  }
  const double footprint = 2 * options.standoff_m * std::tan(options.vertical_fov_rad / 2);
  pitch_m_ = (1 - options.overlap) * footprint;
  // Climb until the top of the footprint reaches the top of the section.
  const double z0 = p.z_min_m + options.start_height_m;
  const double z_end = std::max(z0, p.z_max_m - footprint / 2);
  const double r = chimney.InRadius(z0) - options.standoff_m;
  const double rate = options.speed_mps / std::hypot(r, pitch_m_ / (2 * M_PI));
  duration_s_ = (z_end - z0) / pitch_m_ * 2 * M_PI / rate;
}

Eigen::Isometry3d HelixPath::WorldFromBody(double t_s) const {
  const double z0 = chimney_.params().z_min_m + options_.start_height_m;
  const double r0 = chimney_.InRadius(z0) - options_.standoff_m;
  const double rate = options_.speed_mps / std::hypot(r0, pitch_m_ / (2 * M_PI));
  const double phi = rate * t_s;
  const double z = z0 + pitch_m_ * phi / (2 * M_PI);
  const double r = chimney_.InRadius(z) - options_.standoff_m;  // follows a taper
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
  return pose;
}

io::Trajectory OnboardEstimate(const io::Trajectory& truth, const OnboardErrors& e,
                               std::uint64_t seed) {
  if (truth.empty()) return truth;
  const std::int64_t t0 = truth.start_ns();
  constexpr double kKnotS = 0.5;  // 2 Hz
  const auto knots = static_cast<std::size_t>((truth.end_ns() - t0) * 1e-9 / kKnotS) + 2;
  // Noise and drift at each knot: x, y, z, yaw.
  std::vector<Eigen::Vector4d> noise(knots), drift(knots, Eigen::Vector4d::Zero());
  for (std::size_t k = 0; k < knots; ++k) {
    auto g = [&](int c) { return Gaussian(Hash(seed, k, static_cast<std::uint64_t>(c))); };
    noise[k] = Eigen::Vector4d(g(0) * e.laser_noise_m, g(1) * e.laser_noise_m,
                               g(2) * e.laser_noise_m, g(3) * e.laser_yaw_noise_deg * M_PI / 180);
    if (k > 0) {
      const double step = e.drift_m_per_sqrt_s * std::sqrt(kKnotS);
      drift[k] = drift[k - 1] + Eigen::Vector4d(g(4) * step, g(5) * step, g(6) * step * 0.5, 0);
    }
  }
  const Eigen::AngleAxisd misregistration(e.yaw_misregistration_deg * M_PI / 180,
                                          Eigen::Vector3d::UnitZ());
  std::vector<io::StampedPose> out;
  out.reserve(truth.size());
  for (const io::StampedPose& pose : truth.poses()) {
    const double x = (pose.t_ns - t0) * 1e-9 / kKnotS;
    const auto k = std::min(static_cast<std::size_t>(x), knots - 2);
    const double a = x - static_cast<double>(k);
    const Eigen::Vector4d err = (1 - a) * (noise[k] + drift[k]) + a * (noise[k + 1] + drift[k + 1]);
    io::StampedPose estimate;
    estimate.t_ns = pose.t_ns;
    estimate.world_from_body.linear() = misregistration *
                                        Eigen::AngleAxisd(err[3], Eigen::Vector3d::UnitZ()) *
                                        pose.world_from_body.linear();
    estimate.world_from_body.translation() =
        misregistration * pose.world_from_body.translation() + err.head<3>();
    out.push_back(estimate);
  }
  return io::Trajectory(std::move(out));
}

}  // namespace flue::sim
