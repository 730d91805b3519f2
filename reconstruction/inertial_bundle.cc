#include "reconstruction/inertial_bundle.h"

#include <cmath>

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function_to_functor.h>
#include <ceres/rotation.h>

#include "io/error.h"
#include "reconstruction/imu_factor.h"

namespace flue::recon {
namespace {

// The IMU factor over the bundle adjustment's cam0_from_world blocks and the
// gravity tilt: world_from_body = Tilt * world_from_cam0 * cam0_from_body, the
// velocities turned by the tilt too (the factor's gravity stays -9.81 z).
struct CameraImuFactor {
  CameraImuFactor(ceres::CostFunction* imu, const Eigen::Isometry3d& cam0_from_body)
      : imu(imu),
        cam0_from_body_q(cam0_from_body.linear()),
        cam0_from_body_t(cam0_from_body.translation()) {}

  template <typename T>
  void Body(const T* q_cw, const T* t_cw, const T* v, const Eigen::Quaternion<T>& tilt, T* q_wb,
            T* p_wb, T* v_w) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> cam0_from_world(q_cw);
    const Eigen::Map<const Vec3> t(t_cw), velocity(v);
    const Eigen::Quaternion<T> world_from_cam0 = cam0_from_world.conjugate();
    Eigen::Map<Eigen::Quaternion<T>> world_from_body_q(q_wb);
    Eigen::Map<Vec3> world_from_body_t(p_wb), velocity_in_world(v_w);
    world_from_body_q = tilt * world_from_cam0 * cam0_from_body_q.cast<T>();
    world_from_body_t = tilt * (world_from_cam0 * (cam0_from_body_t.cast<T>() - t));
    velocity_in_world = tilt * velocity;
  }

  template <typename T>
  bool operator()(const T* q_i, const T* t_i, const T* v_i, const T* b_i, const T* q_j,
                  const T* t_j, const T* v_j, const T* tilt, T* residuals) const {
    const T angle_axis[3] = {tilt[0], tilt[1], T(0)};
    T wxyz[4];
    ceres::AngleAxisToQuaternion(angle_axis, wxyz);
    const Eigen::Quaternion<T> tilt_q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    T body_q_i[4], body_p_i[3], body_v_i[3], body_q_j[4], body_p_j[3], body_v_j[3];
    Body(q_i, t_i, v_i, tilt_q, body_q_i, body_p_i, body_v_i);
    Body(q_j, t_j, v_j, tilt_q, body_q_j, body_p_j, body_v_j);
    return imu(body_q_i, body_p_i, body_v_i, b_i, body_q_j, body_p_j, body_v_j, residuals);
  }

  ceres::CostFunctionToFunctor<9, 4, 3, 3, 6, 4, 3, 3> imu;
  Eigen::Quaterniond cam0_from_body_q;
  Eigen::Vector3d cam0_from_body_t;
};

struct BiasPrior {
  Eigen::Matrix<double, 6, 1> inverse_sigma;
  template <typename T>
  bool operator()(const T* bias, T* residuals) const {
    for (int k = 0; k < 6; ++k) residuals[k] = T(inverse_sigma[k]) * bias[k];
    return true;
  }
};

// The stream at `factor` times its rate, linearly interpolated: the
// preintegration holds each sample over its interval (forward Euler), whose
// error on a turning helix is far above the sensor's noise at 200 Hz (2 cm/s
// over 0.5 s, simulated_imu_test.cc) and falls with the step.
std::vector<io::ImuSample> Upsampled(const std::vector<io::ImuSample>& samples, int factor) {
  std::vector<io::ImuSample> out;
  out.reserve(samples.size() * static_cast<std::size_t>(factor));
  for (std::size_t k = 0; k + 1 < samples.size(); ++k) {
    const io::ImuSample& a = samples[k];
    const io::ImuSample& b = samples[k + 1];
    for (int i = 0; i < factor; ++i) {
      const double f = static_cast<double>(i) / factor;
      io::ImuSample s = a;
      s.t_ns = a.t_ns +
               static_cast<std::int64_t>(std::llround(f * static_cast<double>(b.t_ns - a.t_ns)));
      s.gyro_rad_s = (1 - f) * a.gyro_rad_s + f * b.gyro_rad_s;
      s.accel_m_s2 = (1 - f) * a.accel_m_s2 + f * b.accel_m_s2;
      out.push_back(s);
    }
  }
  if (!samples.empty()) out.push_back(samples.back());
  return out;
}

}  // namespace

Eigen::Matrix3d InertialState::Tilt() const {
  const Eigen::Vector3d angle_axis(gravity_tilt_rad.x(), gravity_tilt_rad.y(), 0);
  return ExpSO3(angle_axis);
}

InertialState StartInertialState(const BundleImu& imu) {
  InertialState state;
  const std::size_t n = imu.t_imu_ns.size();
  state.velocity = imu.velocity;
  state.velocity.resize(n, Eigen::Vector3d::Zero());
  state.bias.assign(n, Eigen::Matrix<double, 6, 1>::Zero());
  PreintegrationOptions options;
  options.noise = imu.noise;
  const std::vector<io::ImuSample> samples = Upsampled(imu.samples, imu.upsampling);
  for (std::size_t k = 0; k + 1 < n; ++k)
    state.preintegrations.push_back(
        PreintegrateBetween(samples, imu.t_imu_ns[k], imu.t_imu_ns[k + 1], options));
  return state;
}

void AddInertialFactors(ceres::Problem& problem, const BundleImu& imu, InertialState& state,
                        std::vector<Eigen::Quaterniond>& rotation,
                        std::vector<Eigen::Vector3d>& translation) {
  const Eigen::Vector3d gravity(0, 0, -9.81);
  for (std::size_t k = 0; k < state.preintegrations.size(); ++k) {
    const ImuPreintegration& p = state.preintegrations[k];
    auto* factor = new ceres::AutoDiffCostFunction<CameraImuFactor, 9, 4, 3, 3, 6, 4, 3, 3, 2>(
        new CameraImuFactor(NewImuFactor(p, gravity), imu.cam0_from_body));
    problem.AddResidualBlock(factor, nullptr, rotation[k].coeffs().data(), translation[k].data(),
                             state.velocity[k].data(), state.bias[k].data(),
                             rotation[k + 1].coeffs().data(), translation[k + 1].data(),
                             state.velocity[k + 1].data(), state.gravity_tilt_rad.data());
    problem.AddResidualBlock(NewImuBiasWalkCost(imu.noise, p.dt_s()), nullptr, state.bias[k].data(),
                             state.bias[k + 1].data());
  }
  if (state.bias.empty()) return;
  BiasPrior prior;
  prior.inverse_sigma.head<3>().setConstant(1 / imu.gyro_bias_sigma_rad_s);
  prior.inverse_sigma.tail<3>().setConstant(1 / imu.accel_bias_sigma_m_s2);
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<BiasPrior, 6, 6>(new BiasPrior(prior)),
                           nullptr, state.bias[0].data());
}

}  // namespace flue::recon
