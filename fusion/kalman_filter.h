#pragma once

// The causal baseline: an error-state Kalman filter as a vehicle runs it (Sola,
// "Quaternion kinematics for the error-state Kalman filter", 2017, Sec. 5 and 6):
// the nominal state (position, velocity, world_from_body rotation, gyro and accel
// biases) propagated with every IMU sample, the 15-dimensional error state's
// covariance with it, and each source row, in time order, as an update of position
// and rotation with that source's noise, behind a chi-square gate; a relative
// (odometry) source's rows as body-frame velocities (its motion since its previous
// row), as filters take visual odometry. Only the past
// informs each pose it gives, so it shows what the smoother gains by looking ahead.

#include <cstdint>
#include <vector>

#include "fusion/smoother.h"

namespace flue::fusion {

struct KalmanOptions {
  double gate_chi2 = 22.46;  // poses: 6 dof at 99.9 %; a row beyond it is rejected; 0: none
  double velocity_gate_chi2 = 16.27;  // odometry velocities: 3 dof at 99.9 %; 0: none
  // Start uncertainty (standard deviations).
  double position_m = 0.1, velocity_mps = 0.3, rotation_deg = 3;
  double gyro_bias_rad_s = 0.005, accel_bias_m_s2 = 0.1;
};

struct KalmanResult {
  io::Trajectory trajectory;  // at the output times
  std::size_t updates = 0, rejected = 0;
};

// Starts at `start` (its time within the IMU's span) and reports the pose at each
// of output_times_ns (increasing, >= start.t_ns, within the IMU's span). Throws
// flue::InputError without IMU samples.
KalmanResult KalmanFilter(const FusionInput& input, const std::vector<SourceNoise>& noise,
                          const SmootherState& start,
                          const std::vector<std::int64_t>& output_times_ns,
                          const KalmanOptions& options);

}  // namespace flue::fusion
