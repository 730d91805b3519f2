#include "reconstruction/imu_factor.h"

#include <cmath>
#include <memory>

#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include "io/error.h"

namespace flue::recon {
namespace {

Eigen::Vector3d Gravity() { return {0, 0, -9.81}; }
io::ImuNoise Adis16448() { return {1.6968e-04, 1.9393e-05, 2.0e-3, 3.0e-3}; }

// Constant body rate, sinusoidal position: the states are known in closed form.
struct Motion {
  Eigen::Vector3d omega{0.4, -0.3, 1.0};
  Eigen::Matrix3d Rotation(double t) const { return ExpSO3({0.1, -0.2, 0.3}) * ExpSO3(omega * t); }
  Eigen::Vector3d p(double t) const { return {0.5 * std::sin(2 * t), 0.3 * std::cos(3 * t), t}; }
  Eigen::Vector3d v(double t) const { return {std::cos(2 * t), -0.9 * std::sin(3 * t), 1}; }
  Eigen::Vector3d a(double t) const { return {-2 * std::sin(2 * t), -2.7 * std::cos(3 * t), 0}; }
};

// The state of the body at t as Ceres parameter blocks.
struct State {
  double q[4], p[3], v[3], bias[6];
  State(const Motion& m, double t, const ImuBias& b) {
    const Eigen::Quaterniond quat(m.Rotation(t));
    q[0] = quat.x(), q[1] = quat.y(), q[2] = quat.z(), q[3] = quat.w();
    for (int k = 0; k < 3; ++k) {
      p[k] = m.p(t)[k];
      v[k] = m.v(t)[k];
      bias[k] = b.gyro_rad_s[k];
      bias[k + 3] = b.accel_m_s2[k];
    }
  }
};

constexpr double kTi = 0.2, kTj = 0.7;

// Noise-free measurements with biases `truth`, integrated at the bias `at`.
ImuPreintegration Preintegrate(const ImuBias& truth, const ImuBias& at, double rate_hz = 1e6) {
  const Motion m;
  PreintegrationOptions options;
  options.noise = Adis16448();
  options.bias = at;
  ImuPreintegration p(options);
  const double dt = 1 / rate_hz;
  const auto n = static_cast<int>(std::llround((kTj - kTi) * rate_hz));
  for (int k = 0; k < n; ++k) {
    const double t = kTi + k * dt;
    p.Integrate(m.omega + truth.gyro_rad_s,
                m.Rotation(t).transpose() * (m.a(t) - Gravity()) + truth.accel_m_s2, dt);
  }
  return p;
}

Eigen::Matrix<double, 9, 1> Residual(const ceres::CostFunction& cost, const State& i,
                                     const State& j) {
  const double* blocks[] = {i.q, i.p, i.v, i.bias, j.q, j.p, j.v};
  Eigen::Matrix<double, 9, 1> r;
  EXPECT_TRUE(cost.Evaluate(blocks, r.data(), nullptr));
  return r;
}

ImuBias TrueBias() {
  ImuBias b;
  b.gyro_rad_s = {0.01, -0.015, 0.02};
  b.accel_m_s2 = {0.08, -0.05, 0.12};
  return b;
}

TEST(ImuFactor, ResidualVanishesAtTheTruth) {
  const Motion m;
  const ImuBias bias = TrueBias();
  const std::unique_ptr<ceres::CostFunction> cost(
      NewImuFactor(Preintegrate(bias, bias), Gravity()));
  const State i(m, kTi, bias), j(m, kTj, bias);
  // Whitened: in standard deviations of the preintegrated noise. What is left is
  // the Euler scheme's discretisation at 1 MHz (~5e-7 m/s in dv).
  const double at_truth = Residual(*cost, i, j).lpNorm<Eigen::Infinity>();
  EXPECT_LT(at_truth, 1e-2);
  // One centimetre off in position j is many standard deviations.
  State moved = j;
  moved.p[0] += 0.01;
  EXPECT_GT(Residual(*cost, i, moved).norm(), 10.0);
  std::cout << "whitened residual at the truth " << at_truth << ", 1 cm off "
            << Residual(*cost, i, moved).norm() << "\n";
}

TEST(ImuFactor, BiasStateCorrectsTheIncrements) {
  const Motion m;
  const ImuBias truth = TrueBias();
  ImuBias linearised = truth;  // integrated at a bias estimate that is a little off
  linearised.gyro_rad_s += Eigen::Vector3d(2e-3, -1e-3, 1.5e-3);
  linearised.accel_m_s2 += Eigen::Vector3d(-0.02, 0.03, 0.01);
  const std::unique_ptr<ceres::CostFunction> cost(
      NewImuFactor(Preintegrate(truth, linearised), Gravity()));
  // With the true bias in state i, the first-order correction explains the data ...
  EXPECT_LT(Residual(*cost, State(m, kTi, truth), State(m, kTj, truth)).norm(), 0.1);
  // ... with the linearisation bias it cannot.
  EXPECT_GT(Residual(*cost, State(m, kTi, linearised), State(m, kTj, truth)).norm(), 10.0);
}

TEST(ImuFactor, SolverRecoversTheEndState) {
  const Motion m;
  const ImuBias bias = TrueBias();
  State i(m, kTi, bias), j(m, kTj, bias);
  const State truth = j;
  j.p[0] += 0.2, j.p[2] -= 0.1, j.v[1] += 0.3;
  const Eigen::Quaterniond off = Eigen::Quaterniond(j.q[3], j.q[0], j.q[1], j.q[2]) *
                                 Eigen::Quaterniond(ExpSO3({0.1, -0.05, 0.08}));
  j.q[0] = off.x(), j.q[1] = off.y(), j.q[2] = off.z(), j.q[3] = off.w();
  ceres::Problem problem;
  problem.AddResidualBlock(NewImuFactor(Preintegrate(bias, bias), Gravity()), nullptr, i.q, i.p,
                           i.v, i.bias, j.q, j.p, j.v);
  for (double* block : {i.q, j.q}) problem.SetManifold(block, new ceres::EigenQuaternionManifold);
  for (double* block : {i.q, i.p, i.v, i.bias}) problem.SetParameterBlockConstant(block);
  ceres::Solver::Options options;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(j.p[k], truth.p[k], 1e-6) << k;
    EXPECT_NEAR(j.v[k], truth.v[k], 1e-5) << k;
  }
  const Eigen::Quaterniond got(j.q[3], j.q[0], j.q[1], j.q[2]);
  const Eigen::Quaterniond want(truth.q[3], truth.q[0], truth.q[1], truth.q[2]);
  EXPECT_LT(got.angularDistance(want), 1e-9);
}

TEST(ImuFactor, BiasWalkIsWhitenedByTheRandomWalks) {
  const std::unique_ptr<ceres::CostFunction> cost(NewImuBiasWalkCost(Adis16448(), 0.25));
  const double bi[6] = {0, 0, 0, 0, 0, 0};
  const double bj[6] = {1e-5, 0, 0, 0, 0, 3e-3};
  const double* blocks[] = {bi, bj};
  double r[6];
  ASSERT_TRUE(cost->Evaluate(blocks, r, nullptr));
  EXPECT_NEAR(r[0], 1e-5 / (1.9393e-05 * 0.5), 1e-12);
  EXPECT_NEAR(r[5], 3e-3 / (3.0e-3 * 0.5), 1e-12);
  EXPECT_EQ(r[1], 0.0);
}

TEST(ImuFactor, ZeroNoiseIsAnInputError) {
  PreintegrationOptions options;  // densities of zero: no covariance to whiten with
  ImuPreintegration p(options);
  p.Integrate({0, 0, 1}, {0, 0, 9.81}, 0.005);
  EXPECT_THROW(std::unique_ptr<ceres::CostFunction>(NewImuFactor(p, Gravity())), InputError);
  EXPECT_THROW(std::unique_ptr<ceres::CostFunction>(NewImuBiasWalkCost({}, 0.1)), InputError);
}

}  // namespace
}  // namespace flue::recon
