// flue fuse's core on simulated flights (tests/support/sensor_flight.h): the
// smoother against the truth, beside each source alone and the two baselines.

#include <cstdio>

#include <gtest/gtest.h>

#include "fusion/accuracy.h"
#include "fusion/fusion.h"
#include "tests/support/sensor_flight.h"

namespace flue::fusion {
namespace {

using io::testing::SensorFlight;
using io::testing::SensorFlightOptions;

FusionInput Input(const SensorFlight& f) {
  FusionInput input;
  input.sources.push_back({"laser", "laser.csv", f.sources.laser});
  input.sources.push_back({"vo", "vo.csv", f.sources.vo});
  input.sources.back().relative = true;
  input.sources.push_back({"tags", "tags.csv", f.sources.tags});
  input.imu = f.imu.samples;
  input.imu_noise = f.imu.calibration.noise;
  return input;
}

struct Scores {
  Accuracy fused, kalman, average;
  std::vector<Accuracy> sources;
  double best_source_ate = 1e9;
  double laser_episode_yaw_max_deg = 0;  // the laser's own yaw error at its worst
};

Scores Score(const SensorFlight& f, const FusionInput& input, const FusionResult& r,
             const char* flight) {
  Scores s;
  s.fused = CompareWithTruth(r.fused, f.truth);
  s.kalman = CompareWithTruth(r.kalman, f.truth);
  s.average = CompareWithTruth(r.average, f.truth);
  std::printf("%s (%.1f s): ATE / max yaw error\n", flight, f.duration_s);
  for (const PoseSource& source : input.sources) {
    if (source.poses.size() < 3) continue;
    s.sources.push_back(CompareWithTruth(source.poses, f.truth));
    s.best_source_ate = std::min(s.best_source_ate, s.sources.back().ate_rmse_m);
    std::printf("  %-8s %.4f m  %.2f deg  (%zu rows)\n", source.name.c_str(),
                s.sources.back().ate_rmse_m, s.sources.back().yaw_max_deg, source.poses.size());
  }
  s.laser_episode_yaw_max_deg = s.sources.front().yaw_max_deg;
  for (const auto& [name, a] : {std::pair{"fused", s.fused}, {"kalman", s.kalman},
                                {"average", s.average}}) {
    std::printf("  %-8s %.4f m  %.2f deg\n", name, a.ate_rmse_m, a.yaw_max_deg);
  }
  for (const SourceReport& sr : r.sources) {
    std::printf("  %s: sigma %.4f m %.3f deg, residual rms %.4f m %.3f deg, %zu outlier rows, "
                "%zu episodes\n",
                sr.name.c_str(), sr.noise.position_m, sr.noise.rotation_rad * 180 / M_PI,
                sr.position_rms_m, sr.rotation_rms_deg, sr.outlier_rows, sr.episodes.size());
  }
  std::printf("  smoother %.2f s (%d iterations), kalman %.2f s\n", r.seconds_smoother,
              r.iterations, r.seconds_kalman);
  return s;
}

TEST(Fuse, BeatsEverySourceOnTheMockup) {
  SensorFlightOptions o;
  o.speed_mps = 0.15;
  o.overlap = 0.8;
  const SensorFlight f = io::testing::SimulateSensorFlight(o);
  const FusionInput input = Input(f);
  const FusionResult r = Fuse(input, {});
  const Scores s = Score(f, input, r, "mockup, 0.15 m/s, seed 1");
  EXPECT_LE(s.fused.ate_rmse_m, 0.5 * s.best_source_ate);
  EXPECT_LE(s.fused.yaw_max_deg, 1.0);
  EXPECT_GE(s.laser_episode_yaw_max_deg, 5.0);
}

}  // namespace
}  // namespace flue::fusion
namespace flue::fusion {
TEST(FuseDebug, Profile) {
  io::testing::SensorFlightOptions o;
  o.speed_mps = 0.15;
  o.overlap = 0.8;
  const auto f = io::testing::SimulateSensorFlight(o);
  FusionInput input;
  input.sources.push_back({"laser", "laser.csv", f.sources.laser});
  input.sources.push_back({"vo", "vo.csv", f.sources.vo});
  input.sources.back().relative = true;
  input.sources.push_back({"tags", "tags.csv", f.sources.tags});
  input.imu = f.imu.samples;
  input.imu_noise = f.imu.calibration.noise;
  const FusionResult r = Fuse(input, {});
  for (std::size_t k = 0; k < r.states.size(); k += 20) {
    const auto& s = r.states[k];
    const auto t = f.truth.At(s.t_ns, 1e9);
    const auto e = s.position - t.world_from_body.translation();
    std::printf("t %.1f err %.3f %.3f %.3f  yaw %.2f  bias %.4f %.4f %.4f | %.3f %.3f %.3f\n", (s.t_ns - r.states[0].t_ns) * 1e-9, e.x(), e.y(), e.z(),
                WrapAngle(YawRad(s.rotation.toRotationMatrix()) - YawRad(t.world_from_body.linear())) * 57.3,
                s.bias[0], s.bias[1], s.bias[2], s.bias[3], s.bias[4], s.bias[5]);
  }
  std::printf("true bias %.4f %.4f %.4f | %.3f %.3f %.3f\n", f.imu.bias[0].gyro_rad_s[0], f.imu.bias[0].gyro_rad_s[1], f.imu.bias[0].gyro_rad_s[2], f.imu.bias[0].accel_m_s2[0], f.imu.bias[0].accel_m_s2[1], f.imu.bias[0].accel_m_s2[2]);
}
}
