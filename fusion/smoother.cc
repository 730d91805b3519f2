#include "fusion/smoother.h"

#include <algorithm>
#include <memory>

#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/solver.h>

#include "fusion/imu_carry.h"
#include "io/error.h"
#include "reconstruction/imu_factor.h"
#include "reconstruction/imu_preintegration.h"

namespace flue::fusion {

namespace {

template <typename T>
Eigen::Quaternion<T> FromAngleAxis(const T* aa) {
  T q[4];
  ceres::AngleAxisToQuaternion(aa, q);
  return {q[0], q[1], q[2], q[3]};
}

template <typename T>
void ToAngleAxis(const Eigen::Quaternion<T>& q, T* aa) {
  const T wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
  ceres::QuaternionToAngleAxis(wxyz, aa);
}

// A source row at a time between states a and b (alpha in [0, 1] from a to b):
// r = [Log(R_meas^T R(alpha)) / s_r, (p(alpha) - p_meas) / s_p] with the rotation
// interpolated on the geodesic, R(alpha) = R_a Exp(alpha Log(R_a^T R_b)).
struct PoseResidual {
  Eigen::Quaterniond measured_rotation;
  Eigen::Vector3d measured_position;
  double alpha, inv_sigma_position, inv_sigma_rotation;

  template <typename T>
  bool operator()(const T* q_a, const T* p_a, const T* q_b, const T* p_b, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rot_a(q_a), rot_b(q_b);
    T step[3];
    ToAngleAxis<T>(rot_a.conjugate() * rot_b, step);
    for (T& s : step) s *= T(alpha);
    const Eigen::Quaternion<T> rot = rot_a * FromAngleAxis<T>(step);
    ToAngleAxis<T>(measured_rotation.cast<T>().conjugate() * rot, r);
    for (int i = 0; i < 3; ++i) {
      r[i] *= T(inv_sigma_rotation);
      r[3 + i] = ((T(1 - alpha) * p_a[i] + T(alpha) * p_b[i]) - T(measured_position[i])) *
                 T(inv_sigma_position);
    }
    return true;
  }
};

// With an IMU: a source row at time t in state a's interval, against state a carried
// forward by the samples between them (Forster's increments from t_a to t at the
// pass's bias): R(t) = R_a dR, p(t) = p_a + v_a dt + g dt^2 / 2 + R_a dp. The IMU thus
// places each row exactly where the motion had it, however far from a state.
struct ImuPoseResidual {
  Eigen::Quaterniond measured_rotation;
  Eigen::Vector3d measured_position;
  Eigen::Quaterniond delta_rotation;
  Eigen::Vector3d delta_p, gravity_term;  // dp; v-free part g dt^2 / 2
  double dt, inv_sigma_position, inv_sigma_rotation;

  template <typename T>
  bool operator()(const T* q_a, const T* p_a, const T* v_a, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rot_a(q_a);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> pos_a(p_a), vel_a(v_a);
    ToAngleAxis<T>(measured_rotation.cast<T>().conjugate() * (rot_a * delta_rotation.cast<T>()), r);
    const Eigen::Matrix<T, 3, 1> p =
        pos_a + vel_a * T(dt) + gravity_term.cast<T>() + rot_a * delta_p.cast<T>();
    for (int i = 0; i < 3; ++i) {
      r[i] *= T(inv_sigma_rotation);
      r[3 + i] = (p[i] - T(measured_position[i])) * T(inv_sigma_position);
    }
    return true;
  }
};

// The same with the row's clock offset d (seconds) a parameter: the carried state
// moved on by d at its rates, R = R_a dR Exp(w d), p = ... + (v_a + g dt + R_a dv) d,
// with w the body rate (gyro minus bias) at the row's time.
struct ImuPoseOffsetResidual {
  ImuPoseResidual pose;
  Eigen::Vector3d delta_v, gravity_dt, body_rate;

  template <typename T>
  bool operator()(const T* q_a, const T* p_a, const T* v_a, const T* d, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rot_a(q_a);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> pos_a(p_a), vel_a(v_a);
    const Eigen::Matrix<T, 3, 1> turn = body_rate.cast<T>() * d[0];
    const Eigen::Quaternion<T> rot =
        rot_a * pose.delta_rotation.cast<T>() * FromAngleAxis<T>(turn.data());
    ToAngleAxis<T>(pose.measured_rotation.cast<T>().conjugate() * rot, r);
    const Eigen::Matrix<T, 3, 1> velocity =
        vel_a + gravity_dt.cast<T>() + rot_a * delta_v.cast<T>();
    const Eigen::Matrix<T, 3, 1> p = pos_a + vel_a * T(pose.dt) + pose.gravity_term.cast<T>() +
                                     rot_a * pose.delta_p.cast<T>() + velocity * d[0];
    for (int i = 0; i < 3; ++i) {
      r[i] *= T(pose.inv_sigma_rotation);
      r[3 + i] = (p[i] - T(pose.measured_position[i])) * T(pose.inv_sigma_position);
    }
    return true;
  }
};

// A relative source's motion between states a and b, in a's body frame:
// r = [Log(dR_meas^T R_a^T R_b) / s_r, (R_a^T (p_b - p_a) - dp_meas) / s_p].
struct RelativeResidual {
  Eigen::Quaterniond measured_rotation;
  Eigen::Vector3d measured_translation;
  double inv_sigma_position, inv_sigma_rotation;

  template <typename T>
  bool operator()(const T* q_a, const T* p_a, const T* q_b, const T* p_b, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rot_a(q_a), rot_b(q_b);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> pos_a(p_a), pos_b(p_b);
    ToAngleAxis<T>(measured_rotation.cast<T>().conjugate() * (rot_a.conjugate() * rot_b), r);
    const Eigen::Matrix<T, 3, 1> d = rot_a.conjugate() * (pos_b - pos_a);
    for (int i = 0; i < 3; ++i) {
      r[i] *= T(inv_sigma_rotation);
      r[3 + i] = (d[i] - T(measured_translation[i])) * T(inv_sigma_position);
    }
    return true;
  }
};

// Without an IMU: white acceleration and angular rate between states, weak enough
// to bend to the sources, so every state stays determined between rows.
struct MotionPriorResidual {
  double dt, inv_sigma_position, inv_sigma_velocity, inv_sigma_rotation;

  template <typename T>
  bool operator()(const T* q_a, const T* p_a, const T* v_a, const T* q_b, const T* p_b,
                  const T* v_b, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rot_a(q_a), rot_b(q_b);
    ToAngleAxis<T>(rot_a.conjugate() * rot_b, r);
    for (int i = 0; i < 3; ++i) {
      r[i] *= T(inv_sigma_rotation);
      r[3 + i] = (p_b[i] - p_a[i] - T(0.5 * dt) * (v_a[i] + v_b[i])) * T(inv_sigma_position);
      r[6 + i] = (v_b[i] - v_a[i]) * T(inv_sigma_velocity);
    }
    return true;
  }
};

// A weak prior on the first biases (turn-on spreads of an ADIS16448-class IMU, x10).
struct BiasPriorResidual {
  template <typename T>
  bool operator()(const T* b, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = b[i] / T(0.01);
    for (int i = 3; i < 6; ++i) r[i] = b[i] / T(0.5);
    return true;
  }
};

class ProgressForwarder : public ceres::IterationCallback {
 public:
  ProgressForwarder(const SmootherOptions& o) : options_(o) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (!options_.progress) return ceres::SOLVER_CONTINUE;
    const bool go = options_.progress({options_.stage, static_cast<std::size_t>(s.iteration),
                                       static_cast<std::size_t>(options_.max_iterations)});
    cancelled_ = cancelled_ || !go;
    return go ? ceres::SOLVER_CONTINUE : ceres::SOLVER_ABORT;
  }
  bool cancelled() const { return cancelled_; }

 private:
  const SmootherOptions& options_;
  bool cancelled_ = false;
};

// Index of the last state at or before t (clamped so that a and a + 1 exist).
std::size_t StateBefore(const std::vector<SmootherState>& states, std::int64_t t_ns) {
  const auto it =
      std::upper_bound(states.begin(), states.end(), t_ns,
                       [](std::int64_t t, const SmootherState& s) { return t < s.t_ns; });
  const auto i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, it - states.begin() - 1));
  return std::min(i, states.size() - 2);
}

struct Row {
  std::int64_t t_ns;
  const io::StampedPose* pose;
  const SourceNoise* noise;
  double* time_offset;  // the source's offset block, or null
};

// Gyro minus bias of the sample held at t.
Eigen::Vector3d BodyRate(const std::vector<io::ImuSample>& imu, std::int64_t t,
                         const Eigen::Matrix<double, 6, 1>& bias) {
  auto it = std::upper_bound(imu.begin(), imu.end(), t,
                             [](std::int64_t v, const io::ImuSample& s) { return v < s.t_ns; });
  if (it != imu.begin()) --it;
  return it->gyro_rad_s - bias.head<3>();
}

// One state interval: its IMU factor and bias walk, and a pose factor per absolute
// source row inside it, from one pass over the samples (snapshots at the rows).
void AddInterval(const FusionInput& input, std::size_t k, std::vector<Row>& rows,
                 std::size_t& next_sample, const SmootherOptions& options,
                 std::vector<SmootherState>& x, ceres::Problem& problem, SmootherResult& result) {
  const std::int64_t t0 = x[k].t_ns, t1 = x[k + 1].t_ns;
  recon::PreintegrationOptions o;
  o.noise = input.imu_noise;
  o.bias.gyro_rad_s = x[k].bias.head<3>();  // linearised at the current estimate
  o.bias.accel_m_s2 = x[k].bias.tail<3>();
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.t_ns < b.t_ns; });
  std::vector<std::int64_t> times;
  times.reserve(rows.size());
  for (const Row& row : rows) times.push_back(row.t_ns);
  const auto add_row = [&](std::size_t i, const recon::ImuPreintegration& p) {
    const Row& row = rows[i];
    const double dt = (row.t_ns - t0) * 1e-9;
    auto* r =
        new ImuPoseResidual{Eigen::Quaterniond(row.pose->world_from_body.linear()).normalized(),
                            row.pose->world_from_body.translation(),
                            Eigen::Quaterniond(p.delta_rotation()).normalized(),
                            p.delta_p(),
                            0.5 * input.gravity_in_world * dt * dt,
                            dt,
                            1 / row.noise->position_m,
                            1 / row.noise->rotation_rad};
    ++result.pose_factors;
    if (row.time_offset != nullptr) {
      auto* o = new ImuPoseOffsetResidual{*r, p.delta_v(), input.gravity_in_world * dt,
                                          BodyRate(input.imu, row.t_ns, x[k].bias)};
      delete r;
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<ImuPoseOffsetResidual, 6, 4, 3, 3, 1>(o),
          new ceres::CauchyLoss(options.robust_scale), x[k].rotation.coeffs().data(),
          x[k].position.data(), x[k].velocity.data(), row.time_offset);
      return;
    }
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ImuPoseResidual, 6, 4, 3, 3>(r),
                             new ceres::CauchyLoss(options.robust_scale),
                             x[k].rotation.coeffs().data(), x[k].position.data(),
                             x[k].velocity.data());
  };
  const recon::ImuPreintegration p =
      PreintegrateWithSnapshots(input.imu, t0, t1, o, times, add_row, &next_sample);
  problem.AddResidualBlock(
      recon::NewImuFactor(p, input.gravity_in_world), nullptr, x[k].rotation.coeffs().data(),
      x[k].position.data(), x[k].velocity.data(), x[k].bias.data(),
      x[k + 1].rotation.coeffs().data(), x[k + 1].position.data(), x[k + 1].velocity.data());
  problem.AddResidualBlock(recon::NewImuBiasWalkCost(input.imu_noise, p.dt_s()), nullptr,
                           x[k].bias.data(), x[k + 1].bias.data());
  ++result.imu_factors;
}

void AddImuFactors(const FusionInput& input, const std::vector<SourceNoise>& noise,
                   const SmootherOptions& options, std::vector<SmootherState>& x,
                   ceres::Problem& problem, SmootherResult& result) {
  constexpr double kMaxOffsetS = 0.5;  // beyond first order; give --time-offset instead
  for (std::size_t i = 0; i < input.sources.size(); ++i) {
    if (!input.sources[i].estimate_time_offset || input.sources[i].relative) continue;
    problem.AddParameterBlock(&result.time_offsets_s[i], 1);
    problem.SetParameterLowerBound(&result.time_offsets_s[i], 0, -kMaxOffsetS);
    problem.SetParameterUpperBound(&result.time_offsets_s[i], 0, kMaxOffsetS);
  }
  // The absolute rows by interval; a row at the last state's time goes to the last interval.
  std::vector<std::vector<Row>> rows(x.size() - 1);
  for (std::size_t i = 0; i < input.sources.size(); ++i) {
    if (input.sources[i].relative) continue;
    for (const io::StampedPose& row : input.sources[i].poses.poses()) {
      if (row.t_ns < x.front().t_ns || row.t_ns > x.back().t_ns) continue;
      const std::size_t a = row.t_ns == x.back().t_ns ? x.size() - 2 : StateBefore(x, row.t_ns);
      const bool offset = input.sources[i].estimate_time_offset;
      rows[a].push_back({row.t_ns, &row, &noise[i], offset ? &result.time_offsets_s[i] : nullptr});
    }
  }
  std::size_t next_sample = 0;
  for (std::size_t k = 0; k + 1 < x.size(); ++k)
    AddInterval(input, k, rows[k], next_sample, options, x, problem, result);
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<BiasPriorResidual, 6, 6>(new BiasPriorResidual), nullptr,
      x[0].bias.data());
}

void AddMotionPrior(std::vector<SmootherState>& x, ceres::Problem& problem) {
  constexpr double kAccel = 2.0, kRate = 3.0;  // m/s^2/sqrt(Hz), rad/s/sqrt(Hz)
  for (std::size_t k = 0; k + 1 < x.size(); ++k) {
    const double dt = (x[k + 1].t_ns - x[k].t_ns) * 1e-9;
    auto* r = new MotionPriorResidual{dt, 1 / (kAccel * std::pow(dt, 1.5)),
                                      1 / (kAccel * std::sqrt(dt)), 1 / (kRate * std::sqrt(dt))};
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<MotionPriorResidual, 9, 4, 3, 3, 4, 3, 3>(r), nullptr,
        x[k].rotation.coeffs().data(), x[k].position.data(), x[k].velocity.data(),
        x[k + 1].rotation.coeffs().data(), x[k + 1].position.data(), x[k + 1].velocity.data());
  }
}

void AddRelativeFactors(const PoseSource& source, const SourceNoise& n,
                        std::vector<SmootherState>& x, ceres::Problem& problem,
                        SmootherResult& result) {
  const std::int64_t max_gap = MaxGapNs(source.poses);
  for (std::size_t k = 0; k + 1 < x.size(); ++k) {
    const auto a = SourcePoseAt(source.poses, x[k].t_ns, max_gap);
    const auto b = SourcePoseAt(source.poses, x[k + 1].t_ns, max_gap);
    if (!a || !b) continue;
    const Eigen::Isometry3d motion = a->inverse() * *b;
    const double root_dt = std::sqrt((x[k + 1].t_ns - x[k].t_ns) * 1e-9);
    auto* r = new RelativeResidual{Eigen::Quaterniond(motion.linear()).normalized(),
                                   motion.translation(), 1 / (n.walk_position_m * root_dt),
                                   1 / (n.walk_rotation_rad * root_dt)};
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RelativeResidual, 6, 4, 3, 4, 3>(r),
                             nullptr, x[k].rotation.coeffs().data(), x[k].position.data(),
                             x[k + 1].rotation.coeffs().data(), x[k + 1].position.data());
    ++result.pose_factors;
  }
}

}  // namespace

SmootherResult Smooth(const FusionInput& input, const std::vector<SourceNoise>& noise,
                      const std::vector<SmootherState>& initial, const SmootherOptions& options) {
  if (initial.size() < 2) throw InputError("the smoother needs two or more states");
  SmootherResult result;
  result.states = initial;
  result.time_offsets_s.assign(input.sources.size(), 0.0);
  std::vector<SmootherState>& x = result.states;
  ceres::Problem problem;
  for (SmootherState& s : x) {
    s.rotation.normalize();
    problem.AddParameterBlock(s.rotation.coeffs().data(), 4, new ceres::EigenQuaternionManifold);
  }
  const bool imu = !input.imu.empty();
  if (imu) {
    AddImuFactors(input, noise, options, x, problem, result);
  } else {
    AddMotionPrior(x, problem);
  }
  for (std::size_t i = 0; i < input.sources.size(); ++i) {
    const SourceNoise& n = noise[i];
    if (input.sources[i].relative) {
      AddRelativeFactors(input.sources[i], n, x, problem, result);
      continue;
    }
    if (imu) continue;  // added with the IMU factors
    for (const io::StampedPose& row : input.sources[i].poses.poses()) {
      if (row.t_ns < x.front().t_ns || row.t_ns > x.back().t_ns) continue;
      const std::size_t a = StateBefore(x, row.t_ns);
      const double alpha = static_cast<double>(row.t_ns - x[a].t_ns) /
                           static_cast<double>(x[a + 1].t_ns - x[a].t_ns);
      auto* r = new PoseResidual{Eigen::Quaterniond(row.world_from_body.linear()).normalized(),
                                 row.world_from_body.translation(), alpha, 1 / n.position_m,
                                 1 / n.rotation_rad};
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PoseResidual, 6, 4, 3, 4, 3>(r),
                               new ceres::CauchyLoss(options.robust_scale),
                               x[a].rotation.coeffs().data(), x[a].position.data(),
                               x[a + 1].rotation.coeffs().data(), x[a + 1].position.data());
      ++result.pose_factors;
    }
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = std::max(1, options.threads);
  solver.logging_type = ceres::SILENT;
  ProgressForwarder forwarder(options);
  solver.callbacks.push_back(&forwarder);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (forwarder.cancelled()) throw Cancelled();
  if (summary.termination_type == ceres::FAILURE) {
    throw Error("fusion: the smoother failed: " + summary.message);
  }
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  for (SmootherState& s : x) s.rotation.normalize();
  return result;
}

io::Trajectory ToTrajectory(const std::vector<SmootherState>& states) {
  std::vector<io::StampedPose> poses;
  poses.reserve(states.size());
  for (const SmootherState& s : states) {
    io::StampedPose p;
    p.t_ns = s.t_ns;
    p.world_from_body.linear() = s.rotation.normalized().toRotationMatrix();
    p.world_from_body.translation() = s.position;
    poses.push_back(p);
  }
  return io::Trajectory(std::move(poses));
}

}  // namespace flue::fusion
