// The simulator's IMU against the preintegration: two independent derivations of
// the same motion (finite differences of the helix; integration of the samples).

#include <cmath>

#include <gtest/gtest.h>

#include "reconstruction/imu_preintegration.h"
#include "simulation/chimney_defects.h"
#include "simulation/chimney_presets.h"
#include "simulation/imu.h"

namespace flue::sim {
namespace {

Eigen::Vector3d Gravity() { return {0, 0, -9.81}; }

struct Flight {
  Chimney chimney{PresetParams("mockup"), GenerateDefects(PresetParams("mockup"), 0, 1)};
  HelixPath path{chimney, HelixOptions()};
};

// Velocity and position-increment errors of preintegrating [t_i, t_j] against the path.
std::pair<double, double> IncrementErrors(const Flight& f, double rate_hz) {
  ImuSimOptions options;
  options.rate_hz = rate_hz;
  options.add_noise = false;
  const double ti = 1.0, tj = 1.5, h = 1e-6;
  const SimulatedImu imu = SimulateImu(f.path, 0, ti, tj, options, 1);
  const recon::ImuPreintegration p = recon::PreintegrateBetween(
      imu.samples, static_cast<std::int64_t>(ti * 1e9), static_cast<std::int64_t>(tj * 1e9), {});
  const auto velocity = [&](double t) {
    return Eigen::Vector3d(
        (f.path.WorldFromBody(t + h).translation() - f.path.WorldFromBody(t - h).translation()) /
        (2 * h));
  };
  const Eigen::Isometry3d pose_i = f.path.WorldFromBody(ti), pose_j = f.path.WorldFromBody(tj);
  const Eigen::Matrix3d rot_i_t = pose_i.linear().transpose();
  const double t = tj - ti;
  const Eigen::Vector3d dv = rot_i_t * (velocity(tj) - velocity(ti) - Gravity() * t);
  const Eigen::Vector3d dp = rot_i_t * (pose_j.translation() - pose_i.translation() -
                                        velocity(ti) * t - 0.5 * Gravity() * t * t);
  // A constant turning rate: the held samples give the rotation exactly.
  EXPECT_LT(recon::LogSO3((pose_i.linear().transpose() * pose_j.linear()).transpose() *
                          p.delta_rotation())
                .norm(),
            1e-8);
  return {(p.delta_v() - dv).norm(), (p.delta_p() - dp).norm()};
}

TEST(SimulatedImu, PreintegratesToTheTruePath) {
  const Flight f;
  const auto [v200, p200] = IncrementErrors(f, 200);
  const auto [v2000, p2000] = IncrementErrors(f, 2000);
  std::cout << "simulated IMU, 0.5 s preintegrated: dv error " << v200 << " m/s, dp " << p200
            << " m at 200 Hz; " << v2000 << ", " << p2000 << " at 2 kHz\n";
  // Euler at 200 Hz on this turning helix: 2.2 cm/s, 6 mm over 0.5 s ...
  EXPECT_LT(v200, 0.03);
  EXPECT_LT(p200, 0.008);
  // ... and its first order: ten times the rate, a tenth of the error, so what is
  // left is the scheme's, not a wrong measurement (which would not shrink).
  EXPECT_LT(v2000, 0.15 * v200);
  EXPECT_LT(p2000, 0.15 * p200);
}

TEST(SimulatedImu, NoiseAndBiasWalkHaveTheAdis16448Densities) {
  const Flight f;
  ImuSimOptions clean_options;
  clean_options.add_noise = false;
  const ImuSimOptions options;
  const SimulatedImu noisy = SimulateImu(f.path, 0, 0, 60, options, 7);
  const SimulatedImu clean = SimulateImu(f.path, 0, 0, 60, clean_options, 7);
  ASSERT_EQ(noisy.samples.size(), 12001u);
  double gyro = 0, accel = 0, walk_g = 0, walk_a = 0;
  const std::size_t n = noisy.samples.size();
  for (std::size_t k = 0; k < n; ++k) {
    gyro += (noisy.samples[k].gyro_rad_s - clean.samples[k].gyro_rad_s - noisy.bias[k].gyro_rad_s)
                .squaredNorm();
    accel += (noisy.samples[k].accel_m_s2 - clean.samples[k].accel_m_s2 - noisy.bias[k].accel_m_s2)
                 .squaredNorm();
    if (k > 0) {
      walk_g += (noisy.bias[k].gyro_rad_s - noisy.bias[k - 1].gyro_rad_s).squaredNorm();
      walk_a += (noisy.bias[k].accel_m_s2 - noisy.bias[k - 1].accel_m_s2).squaredNorm();
    }
  }
  const double dt = 0.005;
  // Per-axis deviations within 3 % (36,000 draws each: standard error 0.4 %).
  EXPECT_NEAR(std::sqrt(gyro / (3 * n)), 1.6968e-04 / std::sqrt(dt),
              0.03 * 1.6968e-04 / std::sqrt(dt));
  EXPECT_NEAR(std::sqrt(accel / (3 * n)), 2.0e-3 / std::sqrt(dt), 0.03 * 2.0e-3 / std::sqrt(dt));
  EXPECT_NEAR(std::sqrt(walk_g / (3 * (n - 1))), 1.9393e-05 * std::sqrt(dt),
              0.03 * 1.9393e-05 * std::sqrt(dt));
  EXPECT_NEAR(std::sqrt(walk_a / (3 * (n - 1))), 3.0e-3 * std::sqrt(dt),
              0.03 * 3.0e-3 * std::sqrt(dt));
  // Same seed, same numbers.
  const SimulatedImu again = SimulateImu(f.path, 0, 0, 60, options, 7);
  EXPECT_EQ(again.samples.back().accel_m_s2, noisy.samples.back().accel_m_s2);
}

}  // namespace
}  // namespace flue::sim
