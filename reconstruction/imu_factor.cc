#include "reconstruction/imu_factor.h"

#include <Eigen/Cholesky>
#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include "io/error.h"

namespace flue::recon {

namespace {

// Automatic differentiation, not analytic: the residual's Jacobians need the
// inverse right Jacobian of Log and the bias correction's Exp, easy to get subtly
// wrong, while one factor per keyframe pair costs nothing next to the bundle
// adjustment's hundreds of thousands of reprojections (which are analytic).
struct ImuResidual {
  Eigen::Quaterniond delta_q;
  Eigen::Vector3d delta_v, delta_p, bg, ba, gravity;
  Eigen::Matrix3d drot_dbg, dv_dbg, dv_dba, dp_dbg, dp_dba;
  double dt;
  Matrix9d sqrt_information;  // L^-1 of Sigma = L L^T: r^T Sigma^-1 r = |L^-1 r|^2

  template <typename T>
  bool operator()(const T* q_i, const T* p_i, const T* v_i, const T* b_i, const T* q_j,
                  const T* p_j, const T* v_j, T* residuals) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> rot_i(q_i), rot_j(q_j);
    const Eigen::Map<const Vec3> pos_i(p_i), vel_i(v_i), pos_j(p_j), vel_j(v_j), b_g(b_i),
        b_a(b_i + 3);
    const Vec3 dbg = b_g - bg.cast<T>(), dba = b_a - ba.cast<T>();
    // dR Exp(J_R^g dbg), through Ceres' angle-axis (w, x, y, z order) for Jets.
    const Vec3 phi = drot_dbg.cast<T>() * dbg;
    T correction_wxyz[4];
    ceres::AngleAxisToQuaternion(phi.data(), correction_wxyz);
    const Eigen::Quaternion<T> correction(correction_wxyz[0], correction_wxyz[1],
                                          correction_wxyz[2], correction_wxyz[3]);
    const Eigen::Quaternion<T> error =
        (delta_q.cast<T>() * correction).conjugate() * rot_i.conjugate() * rot_j;
    const T error_wxyz[4] = {error.w(), error.x(), error.y(), error.z()};
    Eigen::Matrix<T, 9, 1> r;
    ceres::QuaternionToAngleAxis(error_wxyz, r.data());
    const Eigen::Matrix<T, 3, 3> rot_i_t = rot_i.conjugate().toRotationMatrix();
    const Vec3 g = gravity.cast<T>();
    const T t(dt);
    r.template segment<3>(3) =
        rot_i_t * (vel_j - vel_i - g * t) -
        (delta_v.cast<T>() + dv_dbg.cast<T>() * dbg + dv_dba.cast<T>() * dba);
    r.template segment<3>(6) =
        rot_i_t * (pos_j - pos_i - vel_i * t - T(0.5) * g * t * t) -
        (delta_p.cast<T>() + dp_dbg.cast<T>() * dbg + dp_dba.cast<T>() * dba);
    Eigen::Map<Eigen::Matrix<T, 9, 1>> whitened(residuals);
    whitened = sqrt_information.cast<T>() * r;
    return true;
  }
};

struct BiasWalkResidual {
  Eigen::Matrix<double, 6, 1> sqrt_information;  // diagonal

  template <typename T>
  bool operator()(const T* b_i, const T* b_j, T* residuals) const {
    for (int k = 0; k < 6; ++k) residuals[k] = T(sqrt_information[k]) * (b_j[k] - b_i[k]);
    return true;
  }
};

}  // namespace

ceres::CostFunction* NewImuFactor(const ImuPreintegration& p,
                                  const Eigen::Vector3d& gravity_in_world) {
  const Eigen::LLT<Matrix9d> llt(p.covariance());
  if (llt.info() != Eigen::Success || p.samples() == 0) {
    throw InputError("IMU factor over " + std::to_string(p.dt_s()) +
                     " s: the preintegrated covariance is not positive definite (noise "
                     "densities of zero, or no samples)");
  }
  // Sigma = L L^T, so Sigma^-1 = L^-T L^-1 and the whitening is L^-1.
  const Matrix9d sqrt_information = llt.matrixL().solve(Matrix9d::Identity());
  auto* residual = new ImuResidual{Eigen::Quaterniond(p.delta_rotation()).normalized(),
                                   p.delta_v(),
                                   p.delta_p(),
                                   p.bias().gyro_rad_s,
                                   p.bias().accel_m_s2,
                                   gravity_in_world,
                                   p.drot_dbg(),
                                   p.dv_dbg(),
                                   p.dv_dba(),
                                   p.dp_dbg(),
                                   p.dp_dba(),
                                   p.dt_s(),
                                   sqrt_information};
  return new ceres::AutoDiffCostFunction<ImuResidual, 9, 4, 3, 3, 6, 4, 3, 3>(residual);
}

ceres::CostFunction* NewImuBiasWalkCost(const io::ImuNoise& noise, double dt_s) {
  if (!(noise.gyro_random_walk > 0) || !(noise.accel_random_walk > 0) || !(dt_s > 0)) {
    throw InputError("IMU bias random walk needs positive random walks and a positive interval");
  }
  BiasWalkResidual residual;
  // A random walk of density s grows by s^2 t in variance over t.
  residual.sqrt_information.head<3>().setConstant(1 / (noise.gyro_random_walk * std::sqrt(dt_s)));
  residual.sqrt_information.tail<3>().setConstant(1 / (noise.accel_random_walk * std::sqrt(dt_s)));
  return new ceres::AutoDiffCostFunction<BiasWalkResidual, 6, 6, 6>(new BiasWalkResidual(residual));
}

}  // namespace flue::recon
