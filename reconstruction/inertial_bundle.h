#pragma once

// The IMU's part of the bundle adjustment (Forster 2017, Sec. VII): between
// consecutive keyframes the preintegrated factor (imu_factor.h) over their
// cam0 poses, a velocity and a bias state per keyframe, the bias random walk
// between them, and a weak prior on the first bias (the sensor's turn-on
// spread). Gravity is (0, 0, -9.81) in a world tilted by two angles about x and
// y that the adjustment refines: the tracked world's z is only the
// accelerometer's guess of up. The first keyframe's pose stays the gauge.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>
#include <ceres/problem.h>

#include "io/imu.h"
#include "reconstruction/imu_preintegration.h"

namespace flue::recon {

struct BundleImu {
  std::vector<io::ImuSample> samples;  // body frame, times increasing
  io::ImuNoise noise;                  // sensor.yaml's densities
  Eigen::Isometry3d cam0_from_body = Eigen::Isometry3d::Identity();
  std::vector<std::int64_t> t_imu_ns;     // per keyframe, IMU clock
  std::vector<Eigen::Vector3d> velocity;  // per keyframe, world: the start
  double gyro_bias_sigma_rad_s = 0.01;    // prior on the first keyframe's bias
  double accel_bias_sigma_m_s2 = 0.2;
  // Preintegrated at this many times the sample rate (linear interpolation):
  // the forward-Euler error of 200 Hz on a turning flight exceeds the noise.
  int upsampling = 10;
};

// What the adjustment moves besides poses and points.
struct InertialState {
  std::vector<Eigen::Vector3d> velocity;                       // world, per keyframe
  std::vector<Eigen::Matrix<double, 6, 1>> bias;               // gyro rad/s, accel m/s^2
  Eigen::Vector2d gravity_tilt_rad = Eigen::Vector2d::Zero();  // about world x, then y
  std::vector<ImuPreintegration> preintegrations;              // keyframe k to k + 1
  // world_true_from_world: the tilt as a rotation.
  Eigen::Matrix3d Tilt() const;
};

// Preintegrates between the keyframes (at zero bias) and starts the states.
// Throws flue::InputError when the samples do not cover a keyframe interval.
InertialState StartInertialState(const BundleImu& imu);

// Adds the factors over `rotation` / `translation` (cam0_from_world, the bundle
// adjustment's blocks, already in the problem) and the state's blocks.
void AddInertialFactors(ceres::Problem& problem, const BundleImu& imu, InertialState& state,
                        std::vector<Eigen::Quaterniond>& rotation,
                        std::vector<Eigen::Vector3d>& translation);

}  // namespace flue::recon
