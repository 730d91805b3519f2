#include "simulation/imu.h"

#include <cmath>
#include <fstream>

#include "io/error.h"
#include "io/text_lines.h"
#include "simulation/noise.h"

namespace flue::sim {

namespace {

// Central differences of the analytic path: O(h^2) truncation (1e-7 relative
// here) against the rounding of positions near 1e2 m divided by h^2 (1e-8 m/s^2).
constexpr double kStepS = 1e-3;
Eigen::Vector3d Gravity() { return {0, 0, -9.81}; }  // world, z up

Eigen::Vector3d LogRotation(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.angle() * aa.axis();
}

}  // namespace

std::string ImuSimOptions::Check() const {
  if (!(rate_hz > 0 && rate_hz <= 2000)) return "IMU rate must be in (0, 2000] Hz";
  if (!(noise.gyro_noise_density >= 0 && noise.accel_noise_density >= 0 &&
        noise.gyro_random_walk >= 0 && noise.accel_random_walk >= 0)) {
    return "IMU noise densities must not be negative";
  }
  if (!(initial_gyro_bias_rad_s >= 0 && initial_accel_bias_m_s2 >= 0))
    return "IMU initial bias spreads must not be negative";
  return {};
}

SimulatedImu SimulateImu(const HelixPath& path, std::int64_t start_ns, double from_s, double to_s,
                         const ImuSimOptions& o, std::uint64_t seed) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  SimulatedImu out;
  out.calibration.noise = o.noise;
  out.calibration.rate_hz = o.rate_hz;
  out.calibration.known = true;
  const double dt = 1 / o.rate_hz;
  const auto count = static_cast<std::size_t>(std::floor((to_s - from_s) * o.rate_hz)) + 1;
  out.samples.resize(count);
  out.bias.resize(count);
  const auto g = [&](std::size_t k, std::uint64_t c) { return Gaussian(Hash(seed, k, c)); };
  Eigen::Vector3d bg = Eigen::Vector3d::Zero(), ba = Eigen::Vector3d::Zero();
  if (o.add_noise) {
    bg = o.initial_gyro_bias_rad_s * Eigen::Vector3d(g(count, 0), g(count, 1), g(count, 2));
    ba = o.initial_accel_bias_m_s2 * Eigen::Vector3d(g(count, 3), g(count, 4), g(count, 5));
  }
  // Discrete white noise of density s at rate 1/dt has deviation s / sqrt(dt); a
  // random walk of density s grows by s sqrt(dt) per sample.
  const double sg = o.noise.gyro_noise_density / std::sqrt(dt);
  const double sa = o.noise.accel_noise_density / std::sqrt(dt);
  const double wg = o.noise.gyro_random_walk * std::sqrt(dt);
  const double wa = o.noise.accel_random_walk * std::sqrt(dt);
  for (std::size_t k = 0; k < count; ++k) {
    const double t = from_s + static_cast<double>(k) * dt;
    const Eigen::Isometry3d before = path.WorldFromBody(t - kStepS);
    const Eigen::Isometry3d now = path.WorldFromBody(t);
    const Eigen::Isometry3d after = path.WorldFromBody(t + kStepS);
    const Eigen::Vector3d omega =
        LogRotation(before.linear().transpose() * after.linear()) / (2 * kStepS);
    const Eigen::Vector3d accel =
        (after.translation() - 2 * now.translation() + before.translation()) / (kStepS * kStepS);
    io::ImuSample& s = out.samples[k];
    s.t_ns = start_ns + static_cast<std::int64_t>(std::llround(t * 1e9));
    s.gyro_rad_s = omega;
    s.accel_m_s2 = now.linear().transpose() * (accel - Gravity());
    if (o.add_noise) {
      s.gyro_rad_s += bg + sg * Eigen::Vector3d(g(k, 0), g(k, 1), g(k, 2));
      s.accel_m_s2 += ba + sa * Eigen::Vector3d(g(k, 3), g(k, 4), g(k, 5));
    }
    out.bias[k] = {s.t_ns, bg, ba};
    if (o.add_noise) {
      bg += wg * Eigen::Vector3d(g(k, 6), g(k, 7), g(k, 8));
      ba += wa * Eigen::Vector3d(g(k, 9), g(k, 10), g(k, 11));
    }
  }
  return out;
}

void WriteImuBiasCsv(const std::string& path, const std::vector<ImuBiasSample>& bias) {
  std::ofstream out = io::OpenForWriting(path);
  out << "#timestamp [ns],b_w_x [rad s^-1],b_w_y [rad s^-1],b_w_z [rad s^-1],"
         "b_a_x [m s^-2],b_a_y [m s^-2],b_a_z [m s^-2]\n";
  for (const ImuBiasSample& b : bias) {
    out << b.t_ns;
    for (int i = 0; i < 3; ++i) out << ',' << io::FormatDouble(b.gyro_rad_s[i]);
    for (int i = 0; i < 3; ++i) out << ',' << io::FormatDouble(b.accel_m_s2[i]);
    out << '\n';
  }
  io::CloseChecked(out, path);
}

}  // namespace flue::sim
