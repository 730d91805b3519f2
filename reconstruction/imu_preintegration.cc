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

// sin(t)/t, (1 - cos t)/t^2 and (t - sin t)/t^3 for t = |phi|, by their series
// below 1e-4 rad (where the closed forms lose digits to cancellation).
struct RotationCoefficients {
  double a, b, c;
  explicit RotationCoefficients(double theta2) {
    if (theta2 < 1e-8) {
      a = 1 - theta2 / 6;
      b = 0.5 - theta2 / 24;
      c = 1.0 / 6 - theta2 / 120;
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

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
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
}

void ImuPreintegration::Integrate(const Eigen::Vector3d& gyro_rad_s,
                                  const Eigen::Vector3d& accel_m_s2, double dt) {
  assert(dt > 0);
  const Eigen::Vector3d a = accel_m_s2 - bias_.accel_m_s2;
  const Eigen::Vector3d phi = (gyro_rad_s - bias_.gyro_rad_s) * dt;
  const RotationCoefficients k(phi.squaredNorm());
  const Eigen::Matrix3d h = Hat(phi), h2 = h * h;
  const Eigen::Matrix3d E = Eigen::Matrix3d::Identity() + k.a * h + k.b * h2;  // Exp(phi)
  const Eigen::Matrix3d Jr = Eigen::Matrix3d::Identity() - k.b * h + k.c * h2;
  const Eigen::Matrix3d& R = delta_R_;  // the rotation at the start of the interval
  const Eigen::Matrix3d M = R * Hat(a);  // dR [a]^
  const double dt2 = dt * dt;

  // Bias Jacobians (Appendix B): p before v before R, each from the previous ones.
  dp_dba_ += dv_dba_ * dt - 0.5 * dt2 * R;
  dp_dbg_ += dv_dbg_ * dt - 0.5 * dt2 * M * dR_dbg_;
  dv_dba_ -= dt * R;
  dv_dbg_ -= dt * M * dR_dbg_;
  dR_dbg_ = E.transpose() * dR_dbg_ - Jr * dt;

  // Covariance (Appendix A): S <- A S A^T + B Sigma_eta B^T with
  //   A = [E^T 0 0; -M dt I 0; -M dt^2/2 I dt I],
  // multiplied out by 3x3 blocks (a dense 9x9 product is 5x the work).
  const Eigen::Matrix3d Avr = -dt * M;  // and Apr = dt/2 Avr
  Matrix9d& S = covariance_;
  Eigen::Matrix<double, 3, 9> Tr = E.transpose() * S.topRows<3>();
  Eigen::Matrix<double, 3, 9> Tv = Avr * S.topRows<3>() + S.middleRows<3>(3);
  Eigen::Matrix<double, 3, 9> Tp = 0.5 * dt * Avr * S.topRows<3>() + dt * S.middleRows<3>(3) +
                                   S.bottomRows<3>();
  const Eigen::Matrix3d AvrT = Avr.transpose();
  const Eigen::Matrix3d rr = Tr.leftCols<3>() * E;
  const Eigen::Matrix3d rv0 = Tr.leftCols<3>() * AvrT;
  const Eigen::Matrix3d vv0 = Tv.leftCols<3>() * AvrT;
  const Eigen::Matrix3d pp0 = Tp.leftCols<3>() * AvrT;
  const Eigen::Matrix3d vr = Tv.leftCols<3>() * E;
  const Eigen::Matrix3d pr = Tp.leftCols<3>() * E;
  const Eigen::Matrix3d pv = Tp.leftCols<3>() * AvrT + Tp.middleCols<3>(3);
  S.block<3, 3>(0, 0) = rr;
  S.block<3, 3>(0, 3) = rv0 + Tr.middleCols<3>(3);
  S.block<3, 3>(0, 6) = 0.5 * dt * rv0 + dt * Tr.middleCols<3>(3) + Tr.rightCols<3>();
  S.block<3, 3>(3, 0) = vr;
  S.block<3, 3>(3, 3) = vv0 + Tv.middleCols<3>(3);
  S.block<3, 3>(3, 6) = 0.5 * dt * vv0 + dt * Tv.middleCols<3>(3) + Tv.rightCols<3>();
  S.block<3, 3>(6, 0) = pr;
  S.block<3, 3>(6, 3) = pv;
  S.block<3, 3>(6, 6) = 0.5 * dt * pp0 + dt * Tp.middleCols<3>(3) + Tp.rightCols<3>();
  // Discrete noise: Sigma = density^2 / dt; R R^T = I leaves the
  // accelerometer's part diagonal.
  const double sg2 = noise_.gyro_noise_density * noise_.gyro_noise_density;
  const double sa2 = noise_.accel_noise_density * noise_.accel_noise_density;
  S.block<3, 3>(0, 0) += sg2 * dt * Jr * Jr.transpose();
  S.block<3, 3>(3, 3).diagonal().array() += sa2 * dt;
  S.block<3, 3>(3, 6).diagonal().array() += 0.5 * sa2 * dt2;
  S.block<3, 3>(6, 3).diagonal().array() += 0.5 * sa2 * dt2;
  S.block<3, 3>(6, 6).diagonal().array() += 0.25 * sa2 * dt2 * dt;

  // The increments themselves (forward Euler, the sample held over dt).
  const Eigen::Vector3d Ra = R * a;
  delta_p_ += delta_v_ * dt + 0.5 * dt2 * Ra;
  delta_v_ += dt * Ra;
  delta_R_ = R * E;
  dt_s_ += dt;
  ++samples_;
}

Eigen::Matrix3d ImuPreintegration::CorrectedDeltaR(const ImuBias& b) const {
  return delta_R_ * ExpSO3(dR_dbg_ * (b.gyro_rad_s - bias_.gyro_rad_s));
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaV(const ImuBias& b) const {
  return delta_v_ + dv_dbg_ * (b.gyro_rad_s - bias_.gyro_rad_s) +
         dv_dba_ * (b.accel_m_s2 - bias_.accel_m_s2);
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaP(const ImuBias& b) const {
  return delta_p_ + dp_dbg_ * (b.gyro_rad_s - bias_.gyro_rad_s) +
         dp_dba_ * (b.accel_m_s2 - bias_.accel_m_s2);
}

ImuPreintegration PreintegrateBetween(const std::vector<io::ImuSample>& samples,
                                      std::int64_t from_ns, std::int64_t to_ns,
                                      const PreintegrationOptions& options) {
  if (!(to_ns > from_ns)) {
    throw InputError("preintegration from t=" + std::to_string(from_ns) + " ns to t=" +
                     std::to_string(to_ns) + " ns: the end must follow the start");
  }
  if (samples.empty() || samples.front().t_ns > from_ns || samples.back().t_ns < to_ns) {
    throw InputError(
        "IMU samples (" +
        (samples.empty() ? std::string("none")
                         : std::to_string(samples.front().t_ns) + " to " +
                               std::to_string(samples.back().t_ns) + " ns") +
        ") do not cover " + std::to_string(from_ns) + " to " + std::to_string(to_ns) + " ns");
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
