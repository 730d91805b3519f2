#pragma once

// The preintegrated IMU factor between keyframes i and j for Ceres (Forster 2017,
// eq. (45)), with bias states, and the bias random walk between them.
//
// ImuFactor: 9 residuals [r_dR, r_dv, r_dp], whitened by the preintegration's
// covariance, over the parameter blocks, in this order:
//   rotation_i (4: Eigen quaternion x, y, z, w; world_from_body), position_i (3),
//   velocity_i (3, world), bias_i (6: gyro rad/s, accel m/s^2),
//   rotation_j (4), position_j (3), velocity_j (3)
// with
//   r_dR = Log( (dR Exp(J_R^g db_g))^T R_i^T R_j )
//   r_dv = R_i^T (v_j - v_i - g t_ij) - (dv + J_v^g db_g + J_v^a db_a)
//   r_dp = R_i^T (p_j - p_i - v_i t_ij - g t_ij^2/2) - (dp + J_p^g db_g + J_p^a db_a)
// and db = bias_i - the bias the increments were integrated at (eq. (44)).
// Quaternion blocks take ceres::EigenQuaternionManifold.
//
// ImuBiasWalkCost: 6 residuals (bias_j - bias_i), whitened by the random walks over
// t_ij; blocks bias_i (6), bias_j (6).

#include <ceres/cost_function.h>

#include "reconstruction/imu_preintegration.h"

namespace flue::recon {

// Throws flue::InputError when the covariance is not positive definite (noise
// densities of zero, or no samples).
ceres::CostFunction* NewImuFactor(const ImuPreintegration& preintegration,
                                  const Eigen::Vector3d& gravity_in_world);

// Throws flue::InputError when a random walk is zero or t_ij is not positive.
ceres::CostFunction* NewImuBiasWalkCost(const io::ImuNoise& noise, double dt_s);

}  // namespace flue::recon
