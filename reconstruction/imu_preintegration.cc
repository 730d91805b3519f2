#include "reconstruction/imu_preintegration.h"

#include <cassert>
#include <cmath>

#include "io/error.h"

namespace flue::recon {

namespace {

Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// sin(t)/t, (1 - cos t)/t^2 and (t - sin t)/t^3 for t = |phi|. Below 0.1 rad (every
// sample of a 200 Hz IMU short of 1100 deg/s) by their Taylor series to t^8, whose
// remainder is under 3e-18: no sqrt, sin or cos on the per-sample path, and no
// cancellation near zero.
struct RotationCoefficients {
  double a, b, c;
  explicit RotationCoefficients(double theta2) {
    if (theta2 < 1e-2) {
      const double t2 = theta2;
      a = 1 - t2 / 6 * (1 - t2 / 20 * (1 - t2 / 42 * (1 - t2 / 72)));
      b = 0.5 * (1 - t2 / 12 * (1 - t2 / 30 * (1 - t2 / 56 * (1 - t2 / 90))));
      c = (1 - t2 / 20 * (1 - t2 / 42 * (1 - t2 / 72 * (1 - t2 / 110)))) / 6;
    } else {
      const double theta = std::sqrt(theta2);
      const double s = std::sin(theta), co = std::cos(theta);
      a = s / theta;
      b = (1 - co) / theta2;
      c = (theta - s) / (theta2 * theta);
    }
  }
};

bool Finite(double v) { return std::isfinite(v) && v >= 0; }

}  // namespace

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& phi) {
  const RotationCoefficients k(phi.squaredNorm());
  const Eigen::Matrix3d h = Hat(phi);
  return Eigen::Matrix3d::Identity() + k.a * h + k.b * h * h;
}

Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& phi) {
  const RotationCoefficients k(phi.squaredNorm());
  const Eigen::Matrix3d h = Hat(phi);
  return Eigen::Matrix3d::Identity() - k.b * h + k.c * h * h;
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& rot) {
  const Eigen::AngleAxisd aa(rot);
  return aa.angle() * aa.axis();
}

std::string PreintegrationOptions::Check() const {
  if (!Finite(noise.gyro_noise_density) || !Finite(noise.accel_noise_density) ||
      !Finite(noise.gyro_random_walk) || !Finite(noise.accel_random_walk)) {
    return "IMU noise densities and random walks must be finite and not negative";
  }
  if (!bias.gyro_rad_s.allFinite() || !bias.accel_m_s2.allFinite()) {
    return "IMU biases must be finite";
  }
  return {};
}

ImuPreintegration::ImuPreintegration(const PreintegrationOptions& options)
    : noise_(options.noise), bias_(options.bias) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  gyro_variance_ = noise_.gyro_noise_density * noise_.gyro_noise_density;
  accel_variance_ = noise_.accel_noise_density * noise_.accel_noise_density;
}

namespace {

// hat(w) x, column by column: a cross product is 9 flops, a 3x3 product 45.
EIGEN_STRONG_INLINE Eigen::Matrix3d SkewTimes(const Eigen::Vector3d& w, const Eigen::Matrix3d& x) {
  Eigen::Matrix3d out;
  for (int c = 0; c < 3; ++c) out.col(c) = w.cross(x.col(c));
  return out;
}

// x hat(w)^T = (hat(w) x^T)^T, row by row.
EIGEN_STRONG_INLINE Eigen::Matrix3d TimesSkewTransposed(const Eigen::Matrix3d& x, const Eigen::Vector3d& w) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r) out.row(r) = w.cross(x.row(r).transpose()).transpose();
  return out;
}

}  // namespace

void ImuPreintegration::Integrate(const Eigen::Vector3d& gyro_rad_s,
                                  const Eigen::Vector3d& accel_m_s2, double dt) {
  assert(dt > 0);
  const Eigen::Matrix3d eye = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d a = accel_m_s2 - bias_.accel_m_s2;
  const Eigen::Vector3d phi = (gyro_rad_s - bias_.gyro_rad_s) * dt;
  const double theta2 = phi.squaredNorm();
  const RotationCoefficients k(theta2);
  const Eigen::Matrix3d h = Hat(phi);
  const Eigen::Matrix3d h2 = phi * phi.transpose() - theta2 * eye;  // hat(phi)^2
  const Eigen::Matrix3d exp_phi = eye + k.a * h + k.b * h2;         // Exp(phi)
  const Eigen::Matrix3d jr = eye - k.b * h + k.c * h2;
  const Eigen::Matrix3d& rot = delta_rotation_;  // the rotation at the start of the interval
  const Eigen::Vector3d rot_a = rot * a;
  const double dt2 = dt * dt;

  // Bias Jacobians (Appendix B): p before v before rot, each from the previous ones.
  const Eigen::Matrix3d m_j = rot * SkewTimes(a, drot_dbg_);  // dR [a]^ dR/dbg
  dp_dba_ += dv_dba_ * dt - 0.5 * dt2 * rot;
  dp_dbg_ += dv_dbg_ * dt - 0.5 * dt2 * m_j;
  dv_dba_ -= dt * rot;
  dv_dbg_ -= dt * m_j;
  drot_dbg_ = exp_phi.transpose() * drot_dbg_ - dt * jr;

  PropagateCovariance(rot_a, rot * phi, (2 * k.c - k.b * k.b - k.c * k.c * theta2), dt);

  // The increments themselves (forward Euler, the sample held over dt).
  delta_p_ += delta_v_ * dt + 0.5 * dt2 * rot_a;
  delta_v_ += dt * rot_a;
  delta_rotation_ = rot * exp_phi;
  dt_s_ += dt;
  ++samples_;
}

// Appendix A's cov <- A cov A^T + B Sigma_eta B^T, with the rotation error taken on the
// left (in frame i: dtheta = dR dphi) so that A's rotation block is the identity
// and its coupling -dt [dR a]^ a cross product:
//   A = [eye 0 0; K eye 0; K dt/2, eye dt, eye],  K = -dt [dR a]^.
// Five times fewer flops than the right-perturbation form; covariance() converts.
// The gyroscope's noise enters as dR jr jr^T dR^T = eye + jj hat(u)^2, u = dR phi.
void ImuPreintegration::PropagateCovariance(const Eigen::Vector3d& rot_a, const Eigen::Vector3d& u,
                                            double jj, double dt) {
  Matrix9d& cov = covariance_left_;
  const Eigen::Vector3d w = -dt * rot_a;  // K = hat(w)
  Eigen::Matrix<double, 3, 9> ks;
  for (int c = 0; c < 9; ++c) ks.col(c) = w.cross(cov.block<3, 1>(0, c));
  const Eigen::Matrix<double, 3, 9> tv = ks + cov.middleRows<3>(3);
  const Eigen::Matrix<double, 3, 9> tp =
      0.5 * dt * ks + dt * cov.middleRows<3>(3) + cov.bottomRows<3>();
  const Eigen::Matrix3d r_k = TimesSkewTransposed(cov.block<3, 3>(0, 0), w);
  const Eigen::Matrix3d v_k = TimesSkewTransposed(tv.leftCols<3>(), w);
  const Eigen::Matrix3d p_k = TimesSkewTransposed(tp.leftCols<3>(), w);
  const Eigen::Matrix3d rv = r_k + cov.block<3, 3>(0, 3);
  const Eigen::Matrix3d rp = 0.5 * dt * r_k + dt * cov.block<3, 3>(0, 3) + cov.block<3, 3>(0, 6);
  const Eigen::Matrix3d vv = v_k + tv.middleCols<3>(3);
  const Eigen::Matrix3d vp = 0.5 * dt * v_k + dt * tv.middleCols<3>(3) + tv.rightCols<3>();
  const Eigen::Matrix3d pp = 0.5 * dt * p_k + dt * tp.middleCols<3>(3) + tp.rightCols<3>();
  // The rotation block keeps S_rr (A's first row is [eye 0 0]).
  cov.block<3, 3>(0, 3) = rv;
  cov.block<3, 3>(3, 0) = rv.transpose();
  cov.block<3, 3>(0, 6) = rp;
  cov.block<3, 3>(6, 0) = rp.transpose();
  cov.block<3, 3>(3, 3) = vv;
  cov.block<3, 3>(3, 6) = vp;
  cov.block<3, 3>(6, 3) = vp.transpose();
  cov.block<3, 3>(6, 6) = pp;
  // Discrete noise: Sigma = density^2 / dt; dR dR^T = eye leaves the accelerometer's
  // part diagonal.
  const double g = gyro_variance_ * dt, acc = accel_variance_ * dt;
  cov.block<3, 3>(0, 0) += g * jj * (u * u.transpose());
  cov.block<3, 3>(0, 0).diagonal().array() += g * (1 - jj * u.squaredNorm());
  cov.block<3, 3>(3, 3).diagonal().array() += acc;
  cov.block<3, 3>(3, 6).diagonal().array() += 0.5 * acc * dt;
  cov.block<3, 3>(6, 3).diagonal().array() += 0.5 * acc * dt;
  cov.block<3, 3>(6, 6).diagonal().array() += 0.25 * acc * dt * dt;
}

Matrix9d ImuPreintegration::covariance() const {
  // Back to the right perturbation dphi = dR^T dtheta of the residual.
  Matrix9d cov = covariance_left_;
  const Eigen::Matrix3d rot_t = delta_rotation_.transpose();
  cov.block<3, 3>(0, 0) = rot_t * covariance_left_.block<3, 3>(0, 0) * delta_rotation_;
  cov.block<3, 6>(0, 3) = rot_t * covariance_left_.block<3, 6>(0, 3);
  cov.block<6, 3>(3, 0) = cov.block<3, 6>(0, 3).transpose();
  return cov;
}

Eigen::Matrix3d ImuPreintegration::CorrectedDeltaRotation(const ImuBias& b) const {
  return delta_rotation_ * ExpSO3(drot_dbg_ * (b.gyro_rad_s - bias_.gyro_rad_s));
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaVelocity(const ImuBias& b) const {
  return delta_v_ + dv_dbg_ * (b.gyro_rad_s - bias_.gyro_rad_s) +
         dv_dba_ * (b.accel_m_s2 - bias_.accel_m_s2);
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaPosition(const ImuBias& b) const {
  return delta_p_ + dp_dbg_ * (b.gyro_rad_s - bias_.gyro_rad_s) +
         dp_dba_ * (b.accel_m_s2 - bias_.accel_m_s2);
}

ImuPreintegration PreintegrateBetween(const std::vector<io::ImuSample>& samples,
                                      std::int64_t from_ns, std::int64_t to_ns,
                                      const PreintegrationOptions& options) {
  if (!(to_ns > from_ns)) {
    throw InputError("preintegration from t=" + std::to_string(from_ns) +
                     " ns to t=" + std::to_string(to_ns) + " ns: the end must follow the start");
  }
  if (samples.empty() || samples.front().t_ns > from_ns || samples.back().t_ns < to_ns) {
    throw InputError("IMU samples (" +
                     (samples.empty() ? std::string("none")
                                      : std::to_string(samples.front().t_ns) + " to " +
                                            std::to_string(samples.back().t_ns) + " ns") +
                     ") do not cover " + std::to_string(from_ns) + " to " + std::to_string(to_ns) +
                     " ns");
  }
  ImuPreintegration result(options);
  for (std::size_t k = 0; k + 1 < samples.size() && samples[k].t_ns < to_ns; ++k) {
    const std::int64_t begin = std::max(samples[k].t_ns, from_ns);
    const std::int64_t end = std::min(samples[k + 1].t_ns, to_ns);
    if (end <= begin) continue;
    result.Integrate(samples[k].gyro_rad_s, samples[k].accel_m_s2,
                     static_cast<double>(end - begin) * 1e-9);
  }
  return result;
}

}  // namespace flue::recon
