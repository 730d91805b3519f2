#include "fusion/kalman_filter.h"

#include <algorithm>

#include <Eigen/Cholesky>

#include "io/error.h"
#include "reconstruction/imu_preintegration.h"

namespace flue::fusion {

namespace {

using Matrix15d = Eigen::Matrix<double, 15, 15>;
using Vector15d = Eigen::Matrix<double, 15, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

struct Measurement {
  std::int64_t t_ns;
  std::size_t source, row;
};

// Error state order: [dp, dv, dtheta (local: R_true = R Exp(dtheta)), dbg, dba].
class Filter {
 public:
  Filter(const SmootherState& s, const io::ImuNoise& noise, const Eigen::Vector3d& gravity,
         const KalmanOptions& o)
      : noise_(noise),
        gravity_(gravity),
        p_(s.position),
        v_(s.velocity),
        rot_(s.rotation.normalized().toRotationMatrix()),
        bg_(s.bias.head<3>()),
        ba_(s.bias.tail<3>()) {
    Vector15d d;
    const double r = o.rotation_deg * M_PI / 180;
    d << Eigen::Vector3d::Constant(o.position_m * o.position_m),
        Eigen::Vector3d::Constant(o.velocity_mps * o.velocity_mps),
        Eigen::Vector3d::Constant(r * r),
        Eigen::Vector3d::Constant(o.gyro_bias_rad_s * o.gyro_bias_rad_s),
        Eigen::Vector3d::Constant(o.accel_bias_m_s2 * o.accel_bias_m_s2);
    cov_ = d.asDiagonal();
  }

  void Propagate(const io::ImuSample& sample, double dt) {
    if (dt <= 0) return;
    const Eigen::Vector3d w = sample.gyro_rad_s - bg_, f = sample.accel_m_s2 - ba_;
    const Eigen::Vector3d a = rot_ * f + gravity_;
    const Eigen::Matrix3d step = recon::ExpSO3(w * dt);
    Matrix15d transition = Matrix15d::Identity();
    transition.block<3, 3>(0, 3).diagonal().setConstant(dt);
    transition.block<3, 3>(3, 6) = -rot_ * Skew(f) * dt;
    transition.block<3, 3>(3, 12) = -rot_ * dt;
    transition.block<3, 3>(6, 6) = step.transpose();
    transition.block<3, 3>(6, 9).diagonal().setConstant(-dt);
    p_ += v_ * dt + 0.5 * a * dt * dt;
    v_ += a * dt;
    rot_ = rot_ * step;
    cov_ = transition * cov_ * transition.transpose();
    // Discrete noise: white densities integrate to s^2 dt, random walks likewise.
    const double sa = noise_.accel_noise_density, sg = noise_.gyro_noise_density;
    const double wg = noise_.gyro_random_walk, wa = noise_.accel_random_walk;
    for (int i = 0; i < 3; ++i) {
      cov_(3 + i, 3 + i) += sa * sa * dt;
      cov_(6 + i, 6 + i) += sg * sg * dt;
      cov_(9 + i, 9 + i) += wg * wg * dt;
      cov_(12 + i, 12 + i) += wa * wa * dt;
    }
  }

  // An odometry source's motion since its previous row as a body-frame velocity:
  // h = R^T v, dh/dv = R^T, dh/dtheta = [R^T v]x. False when the gate rejects it.
  bool UpdateVelocity(const Eigen::Vector3d& v_body, double sigma_mps, double gate_chi2) {
    const Eigen::Matrix3d rt = rot_.transpose();
    const Eigen::Vector3d predicted = rt * v_;
    Eigen::Matrix<double, 3, 15> jacobian = Eigen::Matrix<double, 3, 15>::Zero();
    jacobian.block<3, 3>(0, 3) = rt;
    jacobian.block<3, 3>(0, 6) = Skew(predicted);
    const Eigen::Vector3d y = v_body - predicted;
    const Eigen::Matrix<double, 15, 3> cov_ht = cov_ * jacobian.transpose();
    const Eigen::Matrix3d rn = Eigen::Matrix3d::Identity() * sigma_mps * sigma_mps;
    const Eigen::Matrix3d innovation_cov = jacobian * cov_ht + rn;
    const Eigen::LLT<Eigen::Matrix3d> llt(innovation_cov);
    if (llt.info() != Eigen::Success) return false;
    if (gate_chi2 > 0 && y.dot(llt.solve(y)) > gate_chi2) return false;
    const Eigen::Matrix<double, 15, 3> gain = llt.solve(cov_ht.transpose()).transpose();
    const Matrix15d i_minus_kh = Matrix15d::Identity() - gain * jacobian;
    cov_ = i_minus_kh * cov_ * i_minus_kh.transpose() + gain * rn * gain.transpose();
    Inject(gain * y);
    return true;
  }

  // Returns false when the gate rejects the row.
  bool Update(const Eigen::Isometry3d& measured, const SourceNoise& n, double gate_chi2) {
    Vector6d y;
    y.head<3>() = measured.translation() - p_;
    y.tail<3>() = recon::LogSO3(rot_.transpose() * measured.linear());
    Eigen::Matrix<double, 15, 6> cov_ht;  // P jacobian^T: the position and rotation columns
    cov_ht.leftCols<3>() = cov_.middleCols<3>(0);
    cov_ht.rightCols<3>() = cov_.middleCols<3>(6);
    Matrix6d innovation_cov;
    innovation_cov.topRows<3>() = cov_ht.middleRows<3>(0);
    innovation_cov.bottomRows<3>() = cov_ht.middleRows<3>(6);
    Vector6d rn;
    rn << Eigen::Vector3d::Constant(n.position_m * n.position_m),
        Eigen::Vector3d::Constant(n.rotation_rad * n.rotation_rad);
    innovation_cov += rn.asDiagonal().toDenseMatrix();
    const Eigen::LLT<Matrix6d> llt(innovation_cov);
    if (llt.info() != Eigen::Success) return false;
    if (gate_chi2 > 0 && y.dot(llt.solve(y)) > gate_chi2) return false;
    const Eigen::Matrix<double, 15, 6> gain = llt.solve(cov_ht.transpose()).transpose();
    const Vector15d dx = gain * y;
    // Joseph form: P = (I - gain jacobian) P (I - gain jacobian)^T + gain Rn gain^T.
    Matrix15d i_minus_kh = Matrix15d::Identity();
    i_minus_kh.middleCols<3>(0) -= gain.leftCols<3>();
    i_minus_kh.middleCols<3>(6) -= gain.rightCols<3>();
    cov_ = i_minus_kh * cov_ * i_minus_kh.transpose() + gain * rn.asDiagonal() * gain.transpose();
    Inject(dx);
    return true;
  }

  void Inject(const Vector15d& dx) {
    p_ += dx.segment<3>(0);
    v_ += dx.segment<3>(3);
    rot_ = rot_ * recon::ExpSO3(dx.segment<3>(6));
    bg_ += dx.segment<3>(9);
    ba_ += dx.segment<3>(12);
  }

  Eigen::Isometry3d Pose() const {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::Quaterniond(rot_).normalized().toRotationMatrix();
    pose.translation() = p_;
    return pose;
  }

 private:
  io::ImuNoise noise_;
  Eigen::Vector3d gravity_;
  Eigen::Vector3d p_, v_;
  Eigen::Matrix3d rot_;
  Eigen::Vector3d bg_, ba_;
  Matrix15d cov_;
};

}  // namespace

KalmanResult KalmanFilter(const FusionInput& input, const std::vector<SourceNoise>& noise,
                          const SmootherState& start, const std::vector<std::int64_t>& out_ns,
                          const KalmanOptions& options) {
  const std::vector<io::ImuSample>& imu = input.imu;
  if (imu.empty()) throw InputError("the Kalman filter baseline needs an IMU");
  std::vector<Measurement> rows;
  for (std::size_t s = 0; s < input.sources.size(); ++s) {
    const auto& poses = input.sources[s].poses.poses();
    for (std::size_t r = 0; r < poses.size(); ++r)
      if (poses[r].t_ns >= start.t_ns && !(input.sources[s].relative && r == 0))
        rows.push_back({poses[r].t_ns, s, r});
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const Measurement& a, const Measurement& b) { return a.t_ns < b.t_ns; });
  Filter filter(start, input.imu_noise, input.gravity_in_world, options);
  KalmanResult result;
  std::vector<io::StampedPose> poses;
  std::size_t k = 0;  // the sample held at time t
  while (k + 1 < imu.size() && imu[k + 1].t_ns <= start.t_ns) ++k;
  std::int64_t t = start.t_ns;
  std::size_t next_row = 0, next_out = 0;
  while (next_out < out_ns.size()) {
    const std::int64_t row_t = next_row < rows.size() ? rows[next_row].t_ns : INT64_MAX;
    const std::int64_t event = std::min(row_t, out_ns[next_out]);
    const std::int64_t sample_end = k + 1 < imu.size() ? imu[k + 1].t_ns : INT64_MAX;
    const std::int64_t until = std::min(event, sample_end);
    filter.Propagate(imu[k], (until - t) * 1e-9);
    t = until;
    if (until == sample_end && until < event) {
      ++k;
      continue;
    }
    if (row_t == event) {  // updates before the output at the same time
      const Measurement& m = rows[next_row++];
      const auto& poses = input.sources[m.source].poses.poses();
      bool used = false;
      if (input.sources[m.source].relative) {
        // The source's own motion since its previous row, in its body frame.
        const Eigen::Isometry3d& a = poses[m.row - 1].world_from_body;
        const double dt = (poses[m.row].t_ns - poses[m.row - 1].t_ns) * 1e-9;
        const Eigen::Vector3d v_body =
            a.linear().transpose() *
            (poses[m.row].world_from_body.translation() - a.translation()) / dt;
        used = filter.UpdateVelocity(v_body, noise[m.source].walk_position_m / std::sqrt(dt),
                                     options.velocity_gate_chi2);
      } else {
        used = filter.Update(poses[m.row].world_from_body, noise[m.source], options.gate_chi2);
      }
      ++(used ? result.updates : result.rejected);
      continue;
    }
    poses.push_back({t, filter.Pose()});
    ++next_out;
  }
  result.trajectory = io::Trajectory(std::move(poses));
  return result;
}

}  // namespace flue::fusion
