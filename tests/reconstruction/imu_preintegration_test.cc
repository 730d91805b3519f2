#include "reconstruction/imu_preintegration.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "io/error.h"

namespace flue::recon {
namespace {

Eigen::Vector3d Gravity() { return {0, 0, -9.81}; }

// An exactly known motion: constant body angular velocity, a sinusoidal position.
struct Motion {
  Eigen::Vector3d omega{0.3, -0.5, 1.2};  // rad/s, body
  Eigen::Matrix3d rot0 = ExpSO3({0.2, 0.1, -0.4});
  Eigen::Vector3d amplitude{0.4, 0.3, 0.5}, frequency{2.0, 3.0, 1.5}, phase{0.1, 0.7, 1.3};

  Eigen::Matrix3d Rotation(double t) const { return rot0 * ExpSO3(omega * t); }
  Eigen::Vector3d p(double t) const {
    return (amplitude.array() * (frequency.array() * t + phase.array()).sin()).matrix();
  }
  Eigen::Vector3d v(double t) const {
    return (amplitude.array() * frequency.array() * (frequency.array() * t + phase.array()).cos())
        .matrix();
  }
  Eigen::Vector3d a(double t) const {
    return (-amplitude.array() * frequency.array().square() *
            (frequency.array() * t + phase.array()).sin())
        .matrix();
  }
  // What a noise-free IMU with these biases measures at t.
  io::ImuSample Sample(double t, const ImuBias& bias) const {
    io::ImuSample s;
    s.t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    s.gyro_rad_s = omega + bias.gyro_rad_s;
    s.accel_m_s2 = Rotation(t).transpose() * (a(t) - Gravity()) + bias.accel_m_s2;
    return s;
  }
  std::vector<io::ImuSample> Samples(double t0, double t1, double rate_hz,
                                     const ImuBias& bias) const {
    std::vector<io::ImuSample> samples;
    const auto n = static_cast<int>(std::llround((t1 - t0) * rate_hz));
    for (int k = 0; k <= n; ++k) samples.push_back(Sample(t0 + k / rate_hz, bias));
    return samples;
  }
};

struct Increments {
  Eigen::Matrix3d d_rot;
  Eigen::Vector3d dv, dp;
};

// The definitions, from the exact states.
Increments Exact(const Motion& m, double ti, double tj) {
  const double t = tj - ti;
  const Eigen::Matrix3d rot_i_t = m.Rotation(ti).transpose();
  return {rot_i_t * m.Rotation(tj), rot_i_t * (m.v(tj) - m.v(ti) - Gravity() * t),
          rot_i_t * (m.p(tj) - m.p(ti) - m.v(ti) * t - 0.5 * Gravity() * t * t)};
}

struct Errors {
  double rotation, velocity, position;
  double Max() const { return std::max({rotation, velocity, position}); }
};

Errors ErrorAtRate(double rate_hz, const ImuBias& bias = {}) {
  const Motion m;
  const double ti = 0.1, tj = 0.6;
  PreintegrationOptions options;
  options.bias = bias;
  const ImuPreintegration p = PreintegrateBetween(
      m.Samples(ti, tj, rate_hz, bias), std::llround(ti * 1e9), std::llround(tj * 1e9), options);
  const Increments e = Exact(m, ti, tj);
  return {LogSO3(e.d_rot.transpose() * p.delta_rotation()).norm(), (p.delta_v() - e.dv).norm(),
          (p.delta_p() - e.dp).norm()};
}

TEST(ImuPreintegration, MatchesTheExactTrajectory) {
  ImuBias bias;
  bias.gyro_rad_s = {0.01, -0.02, 0.005};
  bias.accel_m_s2 = {0.1, 0.05, -0.2};
  // The rotation is exact at any rate (a constant rate is what the scheme holds).
  EXPECT_LT(ErrorAtRate(200, bias).rotation, 1e-12);
  // Forward Euler (the paper's scheme): first order in the sample period ...
  const Errors at200 = ErrorAtRate(200, bias), at400 = ErrorAtRate(400, bias);
  EXPECT_LT(at200.Max(), 2e-2);
  EXPECT_NEAR(at400.velocity / at200.velocity, 0.5, 0.05);
  EXPECT_NEAR(at400.position / at200.position, 0.5, 0.05);
  // ... and the increments match the exact ones to 1e-6 at a fine enough rate.
  const Errors fine = ErrorAtRate(4e6, bias);
  std::cout << "errors at 200 Hz: rotation " << at200.rotation << " rad, velocity "
            << at200.velocity << " m/s, position " << at200.position
            << " m; at 4 MHz: " << fine.rotation << ", " << fine.velocity << ", " << fine.position
            << "\n";
  EXPECT_LT(fine.Max(), 1e-6);
}

// Preintegration at bias b over a fixed noisy-looking stream.
ImuPreintegration At(const ImuBias& bias) {
  const Motion m;
  PreintegrationOptions options;
  options.bias = bias;
  ImuPreintegration p(options);
  for (int k = 0; k < 100; ++k) {
    const io::ImuSample s = m.Sample(k * 0.005, {});
    p.Integrate(s.gyro_rad_s, s.accel_m_s2, 0.005);
  }
  return p;
}

double RelativeError(const Eigen::Matrix3d& numeric, const Eigen::Matrix3d& analytic) {
  return (numeric - analytic).norm() / analytic.norm();
}

TEST(ImuPreintegration, BiasJacobiansMatchNumericOnes) {
  ImuBias bias;
  bias.gyro_rad_s = {0.02, -0.01, 0.03};
  bias.accel_m_s2 = {0.2, -0.1, 0.05};
  const ImuPreintegration p = At(bias);
  const double h = 1e-4;
  Eigen::Matrix3d rot_g, v_g, v_a, p_g, p_a, rot_a;
  for (int c = 0; c < 3; ++c) {
    for (const bool gyro : {true, false}) {
      ImuBias plus = bias, minus = bias;
      (gyro ? plus.gyro_rad_s : plus.accel_m_s2)[c] += h;
      (gyro ? minus.gyro_rad_s : minus.accel_m_s2)[c] -= h;
      const ImuPreintegration a = At(plus), b = At(minus);
      const Eigen::Vector3d d_rot = (LogSO3(p.delta_rotation().transpose() * a.delta_rotation()) -
                                     LogSO3(p.delta_rotation().transpose() * b.delta_rotation())) /
                                    (2 * h);
      (gyro ? rot_g : rot_a).col(c) = d_rot;
      (gyro ? v_g : v_a).col(c) = (a.delta_v() - b.delta_v()) / (2 * h);
      (gyro ? p_g : p_a).col(c) = (a.delta_p() - b.delta_p()) / (2 * h);
    }
  }
  std::cout << "relative Jacobian errors: dR/dbg " << RelativeError(rot_g, p.drot_dbg())
            << ", dv/dbg " << RelativeError(v_g, p.dv_dbg()) << ", dv/dba "
            << RelativeError(v_a, p.dv_dba()) << ", dp/dbg " << RelativeError(p_g, p.dp_dbg())
            << ", dp/dba " << RelativeError(p_a, p.dp_dba()) << "\n";
  EXPECT_LT(RelativeError(rot_g, p.drot_dbg()), 1e-5);
  EXPECT_LT(RelativeError(v_g, p.dv_dbg()), 1e-5);
  EXPECT_LT(RelativeError(v_a, p.dv_dba()), 1e-5);
  EXPECT_LT(RelativeError(p_g, p.dp_dbg()), 1e-5);
  EXPECT_LT(RelativeError(p_a, p.dp_dba()), 1e-5);
  EXPECT_LT(rot_a.norm(), 1e-9);  // the rotation does not see the accelerometer's bias
}

TEST(ImuPreintegration, BiasCorrectionIsFirstOrder) {
  const ImuPreintegration p = At({});
  ImuBias moved;
  moved.gyro_rad_s = {0.003, -0.002, 0.004};
  moved.accel_m_s2 = {0.03, 0.02, -0.04};
  const ImuPreintegration again = At(moved);
  // The correction removes all but a second-order remainder of the change.
  const double change_v = (again.delta_v() - p.delta_v()).norm();
  const double change_p = (again.delta_p() - p.delta_p()).norm();
  const double change_R = LogSO3(p.delta_rotation().transpose() * again.delta_rotation()).norm();
  EXPECT_LT((p.CorrectedDeltaVelocity(moved) - again.delta_v()).norm(), 1e-2 * change_v);
  EXPECT_LT((p.CorrectedDeltaPosition(moved) - again.delta_p()).norm(), 1e-2 * change_p);
  EXPECT_LT(LogSO3(p.CorrectedDeltaRotation(moved).transpose() * again.delta_rotation()).norm(),
            1e-2 * change_R);
}

TEST(ImuPreintegration, CovarianceMatchesMonteCarlo) {
  const Motion m;
  PreintegrationOptions options;
  options.noise = {1.6968e-02, 0, 2.0e-1, 0};  // ADIS16448 x100: the first order holds
  const double dt = 0.005;
  const auto run = [&](std::mt19937* rng) {
    ImuPreintegration p(options);
    std::normal_distribution<double> gyro(0, options.noise.gyro_noise_density / std::sqrt(dt));
    std::normal_distribution<double> accel(0, options.noise.accel_noise_density / std::sqrt(dt));
    for (int k = 0; k < 200; ++k) {
      io::ImuSample s = m.Sample(k * dt, {});
      if (rng) {
        s.gyro_rad_s += Eigen::Vector3d(gyro(*rng), gyro(*rng), gyro(*rng));
        s.accel_m_s2 += Eigen::Vector3d(accel(*rng), accel(*rng), accel(*rng));
      }
      p.Integrate(s.gyro_rad_s, s.accel_m_s2, dt);
    }
    return p;
  };
  const ImuPreintegration clean = run(nullptr);
  std::mt19937 rng(7);
  const int runs = 2000;
  Matrix9d sample = Matrix9d::Zero();
  for (int r = 0; r < runs; ++r) {
    const ImuPreintegration noisy = run(&rng);
    Eigen::Matrix<double, 9, 1> e;
    e << LogSO3(clean.delta_rotation().transpose() * noisy.delta_rotation()),
        noisy.delta_v() - clean.delta_v(), noisy.delta_p() - clean.delta_p();
    sample += e * e.transpose() / runs;
  }
  // Each variance within 15 % (its standard error is sqrt(2 / 2000) = 3 %).
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(sample(i, i) / clean.covariance()(i, i), 1.0, 0.15) << "state " << i;
  }
  // And the velocity-position correlation the propagation predicts.
  EXPECT_NEAR(sample(3, 6) / clean.covariance()(3, 6), 1.0, 0.2);
  EXPECT_TRUE(clean.covariance().isApprox(clean.covariance().transpose(), 1e-12));
}

TEST(ImuPreintegration, UncoveredIntervalAndBadNoiseAreInputErrors) {
  const Motion m;
  const std::vector<io::ImuSample> samples = m.Samples(1.0, 2.0, 200, {});
  try {
    PreintegrateBetween(samples, 500'000'000, 1'500'000'000, {});
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("do not cover 500000000 to 1500000000 ns"),
              std::string::npos)
        << e.what();
  }
  PreintegrationOptions bad;
  bad.noise.gyro_noise_density = -1;
  EXPECT_THROW(ImuPreintegration{bad}, InputError);
}

}  // namespace
}  // namespace flue::recon
