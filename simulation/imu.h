#pragma once

// The simulated flight's IMU: what an ADIS16448 (EuRoC's) on the body would
// measure along the smooth helix, as angular rate in the body frame and specific
// force R^T (a - g) with g = (0, 0, -9.81) in the world (z up), plus white noise and
// a bias random walk at the sensor's densities. The body is the IMU (T_BS = I).

#include <cstdint>
#include <vector>

#include "io/imu.h"
#include "simulation/flight_path.h"

namespace flue::sim {

struct ImuSimOptions {
  double rate_hz = 200;  // (0, 2000]
  // ADIS16448: EuRoC's imu0/sensor.yaml.
  io::ImuNoise noise{1.6968e-04, 1.9393e-05, 2.0e-3, 3.0e-3};
  bool add_noise = true;  // false: exact measurements of the path, biases zero
  // Standard deviation of the bias at the start (turn-on bias), rad/s and m/s^2.
  double initial_gyro_bias_rad_s = 1e-3;
  double initial_accel_bias_m_s2 = 0.05;

  std::string Check() const;  // empty when usable
};

struct ImuBiasSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
};

struct SimulatedImu {
  std::vector<io::ImuSample> samples;
  std::vector<ImuBiasSample> bias;  // the true bias at each sample
  io::ImuCalibration calibration;   // what sensor.yaml says
};

// Samples at times start_ns + t for t from from_s to to_s (path time) at the
// rate; the same seed gives the same numbers. flue::InputError for bad options.
SimulatedImu SimulateImu(const HelixPath& path, std::int64_t start_ns, double from_s, double to_s,
                         const ImuSimOptions& options, std::uint64_t seed);

// ground_truth/imu0_bias.csv: "#timestamp [ns],b_w_x [rad s^-1],...,b_a_z [m s^-2]".
void WriteImuBiasCsv(const std::string& path, const std::vector<ImuBiasSample>& bias);

}  // namespace flue::sim
