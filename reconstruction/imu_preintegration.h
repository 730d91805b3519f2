#pragma once

// IMU preintegration on SO(3) (Forster, Carlone, Dellaert, Scaramuzza, "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", IEEE T-RO 2017): the
// rotation, velocity and position increments between two times from the gyroscope
// and accelerometer alone, independent of the start state and of gravity, with
//   - their first-order Jacobians with respect to the biases (Appendix B), so a new
//     bias estimate corrects them without integrating again (eq. (44));
//   - their 9x9 covariance propagated from the sensor's noise densities (Appendix A),
//     in the order [delta rotation (tangent, right perturbation), delta v, delta p].
// Definitions (Sec. V), with world gravity g, body (IMU) frame B, t_ij = t_j - t_i:
//   dR = R_i^T R_j,  dv = R_i^T (v_j - v_i - g t_ij),
//   dp = R_i^T (p_j - p_i - v_i t_ij - g t_ij^2 / 2).
// Each sample is held over its interval (the paper's forward Euler scheme), so the
// increments converge to the continuous ones at first order in the sample period.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "io/imu.h"

namespace flue::recon {

struct ImuBias {
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
};

struct PreintegrationOptions {
  io::ImuNoise noise;  // continuous-time densities, as in sensor.yaml; all >= 0
  ImuBias bias;        // the biases the increments are integrated (linearised) at

  // Empty when usable, else what is wrong.
  std::string Check() const;
};

using Matrix9d = Eigen::Matrix<double, 9, 9>;

class ImuPreintegration {
 public:
  // Throws flue::InputError when the options are invalid.
  explicit ImuPreintegration(const PreintegrationOptions& options);

  // Adds one sample held constant for dt_s (> 0; asserted).
  void Integrate(const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2, double dt_s);

  double dt_s() const { return dt_s_; }
  std::size_t samples() const { return samples_; }
  const Eigen::Matrix3d& delta_rotation() const { return delta_rotation_; }
  const Eigen::Vector3d& delta_v() const { return delta_v_; }
  const Eigen::Vector3d& delta_p() const { return delta_p_; }
  Matrix9d covariance() const;
  const ImuBias& bias() const { return bias_; }
  // d(dR)/d(b_g) in the tangent space (right perturbation), and the others.
  const Eigen::Matrix3d& drot_dbg() const { return drot_dbg_; }
  const Eigen::Matrix3d& dv_dbg() const { return dv_dbg_; }
  const Eigen::Matrix3d& dv_dba() const { return dv_dba_; }
  const Eigen::Matrix3d& dp_dbg() const { return dp_dbg_; }
  const Eigen::Matrix3d& dp_dba() const { return dp_dba_; }

  // The increments at another bias, to first order (eq. (44)).
  Eigen::Matrix3d CorrectedDeltaRotation(const ImuBias& bias) const;
  Eigen::Vector3d CorrectedDeltaVelocity(const ImuBias& bias) const;
  Eigen::Vector3d CorrectedDeltaPosition(const ImuBias& bias) const;

 private:
  void PropagateCovariance(const Eigen::Vector3d& rot_a, const Eigen::Vector3d& u, double jj,
                           double dt);

  io::ImuNoise noise_;
  ImuBias bias_;
  double gyro_variance_ = 0, accel_variance_ = 0;  // densities squared
  double dt_s_ = 0;
  std::size_t samples_ = 0;
  Eigen::Matrix3d delta_rotation_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d delta_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d delta_p_ = Eigen::Vector3d::Zero();
  Matrix9d covariance_left_ = Matrix9d::Zero();  // rotation error on the left, frame i
  Eigen::Matrix3d drot_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dba_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dba_ = Eigen::Matrix3d::Zero();
};

// Preintegrates the stream from from_ns to to_ns: sample k is held from its time
// to the next sample's, the intervals clipped to [from_ns, to_ns]. Throws
// flue::InputError naming the times when the samples do not cover the interval
// (the first sample must be at or before from_ns, the last at or after to_ns).
ImuPreintegration PreintegrateBetween(const std::vector<io::ImuSample>& samples,
                                      std::int64_t from_ns, std::int64_t to_ns,
                                      const PreintegrationOptions& options);

// SO(3) helpers (Forster Sec. II): exponential and logarithm maps, right Jacobian.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& phi);
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& rot);
Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& phi);

}  // namespace flue::recon
