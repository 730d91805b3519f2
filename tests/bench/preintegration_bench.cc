// IMU preintegration speed. Goal (issue 23): >= 5 million IMU samples/s with the
// bias Jacobians and the 9x9 covariance. Input: 10 minutes of 200 Hz samples
// (120,000) of a turning, accelerating motion, preintegrated in windows of 20
// samples (keyframes at 10 Hz), best of 5 passes. Peer in the same run: the
// naive integration people write first, Euler with an Eigen::AngleAxisd rotation
// per sample (rotation, velocity and position only: no Jacobians, no covariance).
//
//   build/tests/bench/flue_bench_preintegration [--minutes N]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/stopwatch.h"
#include "reconstruction/imu_preintegration.h"

namespace {

constexpr double kDt = 0.005;
constexpr int kWindow = 20;

std::vector<flue::io::ImuSample> Stream(int minutes) {
  std::vector<flue::io::ImuSample> samples(static_cast<std::size_t>(minutes * 60 * 200));
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double t = static_cast<double>(k) * kDt;
    samples[k].t_ns = static_cast<std::int64_t>(k) * 5'000'000;
    samples[k].gyro_rad_s = {0.5 * std::sin(0.7 * t), 0.3 * std::cos(1.1 * t),
                             2.9 * std::sin(0.2 * t)};
    samples[k].accel_m_s2 = {std::sin(2 * t), 0.5 * std::cos(3 * t), 9.81 + 0.2 * std::sin(t)};
  }
  return samples;
}

// Samples/s of `pass` (which returns a checksum so nothing is optimised away).
template <typename Pass>
double Rate(const std::vector<flue::io::ImuSample>& samples, Pass pass, double* checksum) {
  double best = 1e30;
  for (int run = 0; run < 5; ++run) {
    const auto start = flue::SteadyClock::now();
    *checksum = pass(samples);
    best = std::min(best, flue::SecondsSince(start));
  }
  return static_cast<double>(samples.size()) / best;
}

double Preintegrate(const std::vector<flue::io::ImuSample>& samples) {
  flue::recon::PreintegrationOptions options;
  options.noise = {1.6968e-04, 1.9393e-05, 2.0e-3, 3.0e-3};
  double sum = 0;
  for (std::size_t first = 0; first < samples.size(); first += kWindow) {
    flue::recon::ImuPreintegration p(options);
    const std::size_t end = std::min(samples.size(), first + kWindow);
    for (std::size_t k = first; k < end; ++k)
      p.Integrate(samples[k].gyro_rad_s, samples[k].accel_m_s2, kDt);
    sum += p.delta_p().x() + p.covariance()(8, 8) + p.dp_dbg()(0, 0);
  }
  return sum;
}

double NaiveEuler(const std::vector<flue::io::ImuSample>& samples) {
  double sum = 0;
  for (std::size_t first = 0; first < samples.size(); first += kWindow) {
    Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
    Eigen::Vector3d v = Eigen::Vector3d::Zero(), p = Eigen::Vector3d::Zero();
    const std::size_t end = std::min(samples.size(), first + kWindow);
    for (std::size_t k = first; k < end; ++k) {
      const Eigen::Vector3d& w = samples[k].gyro_rad_s;
      const Eigen::Vector3d a = rot * samples[k].accel_m_s2;
      p += v * kDt + 0.5 * kDt * kDt * a;
      v += a * kDt;
      const double angle = w.norm() * kDt;
      if (angle > 0) rot = rot * Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix();
    }
    sum += p.x();
  }
  return sum;
}

}  // namespace

int main(int argc, char** argv) {
  int minutes = 10;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--minutes") == 0) minutes = std::stoi(argv[i + 1]);
  const std::vector<flue::io::ImuSample> samples = Stream(minutes);
  double ours_sum = 0, naive_sum = 0;
  const double ours = Rate(samples, Preintegrate, &ours_sum);
  const double naive = Rate(samples, NaiveEuler, &naive_sum);
  std::printf("%zu samples (%d min at 200 Hz) in windows of %d\n", samples.size(), minutes,
              kWindow);
  std::printf("preintegration (dR dv dp, bias Jacobians, 9x9 covariance): %.2f M samples/s %s\n",
              ours * 1e-6, ours >= 5e6 ? "(goal >= 5 M/s: met)" : "(goal >= 5 M/s: NOT met)");
  std::printf("naive Euler + AngleAxisd per sample (values only):          %.2f M samples/s\n",
              naive * 1e-6);
  std::printf("ratio ours / naive: %.2f   (checksums %.6g %.6g)\n", ours / naive, ours_sum,
              naive_sum);
  return 0;
}
