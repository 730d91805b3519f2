#pragma once

// The batch smoother: one Ceres factor graph over the whole flight. States at
// fixed times (rotation world_from_body, position, velocity, IMU biases), linked by
// the preintegrated IMU factors and bias random walks of reconstruction/imu_factor.h
// (or, without an IMU, a weak constant-velocity prior); one pose factor per source
// row, interpolating between the two states around its time, whitened by the
// source's noise and under a Cauchy loss, so rows far from the consensus (the
// laser's yaw episodes) lose their pull instead of bending the trajectory. A relative
// (odometry) source gives one factor per state interval on the motion over it,
// without a robust loss: its drift is in its walk noise, and it is what holds the
// motion through a laser episode when there is no IMU (with a loss, the few intervals
// at an episode's onset gave way to the episode's many consistent rows).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "fusion/pose_source.h"
#include "io/imu.h"
#include "io/progress.h"
#include "io/trajectory.h"

namespace flue::fusion {

struct FusionInput {
  std::vector<PoseSource> sources;
  std::vector<io::ImuSample> imu;  // empty: no IMU; else sorted, covering the states' times
  io::ImuNoise imu_noise;          // densities as in sensor.yaml
  Eigen::Vector3d gravity_in_world{0, 0, -9.81};
};

struct SmootherState {
  std::int64_t t_ns = 0;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // world_from_body
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 1> bias = Eigen::Matrix<double, 6, 1>::Zero();  // gyro, accel
};

// The states' poses as a trajectory (world_from_body at each state's time).
io::Trajectory ToTrajectory(const std::vector<SmootherState>& states);

struct SmootherOptions {
  double robust_scale = 3;  // Cauchy scale on a pose factor's whitened 6-residual, sigmas
  int max_iterations = 30;
  int threads = 2;
  std::string stage = "smoothing";  // progress stage name
  ProgressCallback progress;        // called per solver iteration; false stops (flue::Cancelled)
};

struct SmootherResult {
  std::vector<SmootherState> states;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  std::size_t pose_factors = 0, imu_factors = 0;
  // Per source: the clock offset found (to add to its stamps), 0 where not estimated.
  std::vector<double> time_offsets_s;
};

// Refines `initial` (two or more states, increasing times) against every source row
// inside the states' span; noise[i] belongs to input.sources[i]. Throws
// flue::InputError when the IMU does not cover the states, flue::Cancelled,
// flue::Error when the solver fails.
SmootherResult Smooth(const FusionInput& input, const std::vector<SourceNoise>& noise,
                      const std::vector<SmootherState>& initial, const SmootherOptions& options);

}  // namespace flue::fusion
