// flue fuse speed. Goal (issue 23): fusing 10 minutes of 200 Hz IMU with three
// sources in <= 2 s here. Input: a simulated industrial-chimney flight of 600 s
// (120,000 IMU samples; laser 10 Hz, visual odometry 20 Hz, tags 10 Hz below 2.2 m),
// the default FusionOptions (two smoother passes, noise estimated), best of 3 runs.
// Peer in the same run: the error-state Kalman filter baseline on the same inputs
// with the same noise (IMU propagation at 200 Hz, every row an update).
//
//   build/tests/bench/flue_bench_fuse [--minutes N] [--state-rate HZ (0: the default)]

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

#include "fusion/accuracy.h"
#include "fusion/fusion.h"
#include "io/stopwatch.h"
#include "tests/support/sensor_flight.h"

int main(int argc, char** argv) {
  double minutes = 10;
  double state_rate_hz = 0;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--minutes") == 0) minutes = std::stod(argv[i + 1]);
    if (std::strcmp(argv[i], "--state-rate") == 0) state_rate_hz = std::stod(argv[i + 1]);
  }
  namespace fusion = flue::fusion;
  flue::io::testing::SensorFlightOptions o;
  o.preset = "industrial";
  o.duration_s = minutes * 60;
  o.speed_mps = 0.145 * 10 / minutes;  // the helix up the 15 m section in that time
  const auto flight = flue::io::testing::SimulateSensorFlight(o);
  fusion::FusionInput input;
  input.sources = {{"laser", "laser.csv", flight.sources.laser},
                   {"vo", "vo.csv", flight.sources.vo},
                   {"tags", "tags.csv", flight.sources.tags}};
  input.sources[1].relative = true;
  input.imu = flight.imu.samples;
  input.imu_noise = flight.imu.calibration.noise;
  std::printf("%.0f s flight: %zu IMU samples, rows laser %zu, vo %zu, tags %zu\n",
              flight.duration_s, input.imu.size(), flight.sources.laser.size(),
              flight.sources.vo.size(), flight.sources.tags.size());
  fusion::FusionOptions options;
  options.baselines = false;
  options.state_rate_hz = state_rate_hz;
  double best_fuse = 1e30, best_kalman = 1e30;
  fusion::FusionResult result;
  fusion::KalmanResult kalman;
  for (int run = 0; run < 3; ++run) {
    auto start = flue::SteadyClock::now();
    result = fusion::Fuse(input, options);
    best_fuse = std::min(best_fuse, flue::SecondsSince(start));
    std::vector<fusion::SourceNoise> noise;
    for (const auto& s : result.sources) noise.push_back(s.noise);
    std::vector<std::int64_t> times;
    for (const auto& s : result.states) times.push_back(s.t_ns);
    fusion::SmootherState first = result.states.front();
    start = flue::SteadyClock::now();
    kalman = fusion::KalmanFilter(input, noise, first, times, {});
    best_kalman = std::min(best_kalman, flue::SecondsSince(start));
  }
  const auto fused = fusion::CompareWithTruth(result.fused, flight.truth);
  const auto filtered = fusion::CompareWithTruth(kalman.trajectory, flight.truth);
  std::printf(
      "smoother: %.2f s (goal <= 2 s; the solver passes %.2f s of the last run), %zu states, "
      "%d iterations in %d passes, ATE %.4f m, max yaw error %.2f deg\n",
      best_fuse, result.seconds_smoother, result.states.size(), result.iterations, result.passes, fused.ate_rmse_m,
      fused.yaw_max_deg);
  std::printf("kalman filter (peer): %.2f s, ATE %.4f m, max yaw error %.2f deg\n", best_kalman,
              filtered.ate_rmse_m, filtered.yaw_max_deg);
  std::printf("ratio smoother / kalman: %.1f\n", best_fuse / best_kalman);
  return best_fuse <= 2.0 ? 0 : 1;
}
