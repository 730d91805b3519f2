// flue fuse's core on simulated flights (tests/support/sensor_flight.h): the
// smoother against the truth, beside each source alone and the two baselines.
// Metrics: ATE = RMSE of positions after Horn's rigid alignment (fusion/accuracy.h);
// yaw error = |yaw(estimate) - yaw(truth)| without alignment, its maximum over the flight.

#include "fusion/fusion.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "fusion/accuracy.h"
#include "fusion/pose_average.h"
#include "io/error.h"
#include "reconstruction/imu_preintegration.h"
#include "tests/support/sensor_flight.h"

namespace flue::fusion {
namespace {

using io::testing::SensorFlight;
using io::testing::SensorFlightOptions;

FusionInput Input(const SensorFlight& f, bool imu = true) {
  FusionInput input;
  input.sources.push_back({"laser", "laser.csv", f.sources.laser});
  input.sources.push_back({"vo", "vo.csv", f.sources.vo});
  input.sources.back().relative = true;
  input.sources.push_back({"tags", "tags.csv", f.sources.tags});
  if (imu) {
    input.imu = f.imu.samples;
    input.imu_noise = f.imu.calibration.noise;
  }
  return input;
}

struct Scores {
  Accuracy fused, kalman, average;
  double best_source_ate = 1e9;
  double laser_yaw_max_deg = 0;
};

// Scores every method and source and prints them (the numbers the report quotes).
Scores Score(const SensorFlight& f, const FusionInput& input, const FusionResult& r,
             const char* flight) {
  Scores s;
  std::printf("%s (%.1f s): ATE, max yaw error\n", flight, f.duration_s);
  for (const PoseSource& source : input.sources) {
    const Accuracy a = CompareWithTruth(source.poses, f.truth);
    s.best_source_ate = std::min(s.best_source_ate, a.ate_rmse_m);
    if (source.name == "laser") s.laser_yaw_max_deg = a.yaw_max_deg;
    std::printf("  %-8s %.4f m  %5.2f deg  (%zu rows)\n", source.name.c_str(), a.ate_rmse_m,
                a.yaw_max_deg, source.poses.size());
  }
  s.fused = CompareWithTruth(r.fused, f.truth);
  std::printf("  %-8s %.4f m  %5.2f deg  (%.2f s, %d iterations)\n", "fused", s.fused.ate_rmse_m,
              s.fused.yaw_max_deg, r.seconds_smoother, r.iterations);
  if (!r.kalman.empty()) {
    s.kalman = CompareWithTruth(r.kalman, f.truth);
    std::printf("  %-8s %.4f m  %5.2f deg\n", "kalman", s.kalman.ate_rmse_m, s.kalman.yaw_max_deg);
  }
  s.average = CompareWithTruth(r.average, f.truth);
  std::printf("  %-8s %.4f m  %5.2f deg\n", "average", s.average.ate_rmse_m, s.average.yaw_max_deg);
  return s;
}

// Every true laser episode longer than 2 s overlaps a detected one, and every
// detected laser episode overlaps a true one.
void ExpectEpisodesFound(const SensorFlight& f, const FusionResult& r) {
  const SourceReport& laser = r.sources.front();
  const std::int64_t t0 = f.sources.laser.start_ns() - 13'000'000;  // the laser's phase
  const auto overlaps = [&](const sim::YawEpisode& truth, const OutlierEpisode& found) {
    return (found.start_ns - t0) * 1e-9 < truth.end_s && (found.end_ns - t0) * 1e-9 > truth.start_s;
  };
  for (const sim::YawEpisode& truth : f.sources.laser_episodes) {
    bool found = false;
    for (const OutlierEpisode& e : laser.episodes) found = found || overlaps(truth, e);
    EXPECT_TRUE(found) << "episode " << truth.start_s << "-" << truth.end_s << " s, "
                       << truth.yaw_deg << " deg";
  }
  for (const OutlierEpisode& e : laser.episodes) {
    bool real = false;
    for (const sim::YawEpisode& truth : f.sources.laser_episodes) real = real || overlaps(truth, e);
    EXPECT_TRUE(real) << "detected " << (e.start_ns - t0) * 1e-9 << " s";
  }
}

void ExpectFusionWins(const SensorFlightOptions& o, const char* name) {
  const SensorFlight f = io::testing::SimulateSensorFlight(o);
  ASSERT_FALSE(f.sources.laser_episodes.empty());
  const FusionInput input = Input(f);
  const FusionResult r = Fuse(input, {});
  const Scores s = Score(f, input, r, name);
  EXPECT_LE(s.fused.ate_rmse_m, 0.5 * s.best_source_ate);
  EXPECT_LE(s.fused.yaw_max_deg, 1.0);
  EXPECT_GE(s.laser_yaw_max_deg, 4.0);  // the laser alone: its episodes (5 to 10 deg)
  // The baselines ran over the same span.
  EXPECT_GT(s.kalman.poses, r.fused.size() / 2);
  EXPECT_GT(s.average.poses, r.fused.size() / 2);
  ExpectEpisodesFound(f, r);
}

TEST(Fuse, SlowMockupFlight) {
  SensorFlightOptions o;
  o.speed_mps = 0.15;
  o.overlap = 0.8;
  ExpectFusionWins(o, "mockup, 0.15 m/s, overlap 0.8, seed 1");
}

TEST(Fuse, FastIndustrialFlight) {
  SensorFlightOptions o;
  o.preset = "industrial";
  o.speed_mps = 1.5;
  o.seed = 2;
  ExpectFusionWins(o, "industrial, 1.5 m/s, seed 2");
}

TEST(Fuse, MockupCloserToTheWall) {
  SensorFlightOptions o;
  o.speed_mps = 0.3;
  o.overlap = 0.85;
  o.standoff_m = 1.0;
  o.seed = 3;
  o.sources.tags.max_height_m = 1.8;
  ExpectFusionWins(o, "mockup, 0.3 m/s, standoff 1.0 m, tags below 1.8 m, seed 3");
}

TEST(Fuse, WithoutImuStillRejectsTheEpisodes) {
  SensorFlightOptions o;
  o.speed_mps = 0.15;
  o.overlap = 0.8;
  const SensorFlight f = io::testing::SimulateSensorFlight(o);
  const FusionInput input = Input(f, false);
  const FusionResult r = Fuse(input, {});
  const Scores s = Score(f, input, r, "mockup without IMU, 0.15 m/s, seed 1");
  EXPECT_TRUE(r.kalman.empty());
  EXPECT_LE(s.fused.ate_rmse_m, s.best_source_ate);
  EXPECT_LE(s.fused.yaw_max_deg, 0.5 * s.laser_yaw_max_deg);
}

TEST(Fuse, GivenNoiseIsKept) {
  SensorFlightOptions o;
  o.speed_mps = 0.5;
  o.duration_s = 10;
  const SensorFlight f = io::testing::SimulateSensorFlight(o);
  FusionInput input = Input(f);
  input.sources[2].position_sigma_m = 0.012;
  input.sources[2].rotation_sigma_deg = 0.4;
  const FusionResult r = Fuse(input, {});
  EXPECT_NEAR(r.sources[2].noise.position_m, 0.012, 1e-12);
  EXPECT_NEAR(r.sources[2].noise.rotation_rad, 0.4 * M_PI / 180, 1e-12);
  EXPECT_FALSE(r.sources[2].noise_estimated);
  EXPECT_TRUE(r.sources[0].noise_estimated);
  // The laser's estimated noise is near its simulated white noise (1-2 cm per axis, 0.2-0.5 deg).
  EXPECT_GT(r.sources[0].noise.position_m, 0.008);
  EXPECT_LT(r.sources[0].noise.position_m, 0.03);
}

TEST(Fuse, SourcesThatNeverOverlapAreNamed) {
  SensorFlightOptions o;
  o.duration_s = 6;
  const SensorFlight f = io::testing::SimulateSensorFlight(o);
  FusionInput input = Input(f, false);
  std::vector<io::StampedPose> late = f.sources.tags.poses();
  for (io::StampedPose& p : late) p.t_ns += 3'600'000'000'000;  // an hour later
  input.sources[2] = {"tags", "flight/sources/tags.csv", io::Trajectory(late)};
  try {
    Fuse(input, {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("flight/sources/tags.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("never overlaps"), std::string::npos) << e.what();
  }
}

TEST(Fuse, BadOptionsAreReported) {
  FusionOptions o;
  o.noise_passes = 3;
  EXPECT_FALSE(o.Check().empty());
  o = {};
  o.state_rate_hz = 0.1;
  EXPECT_FALSE(o.Check().empty());
  EXPECT_THROW(Fuse({}, o), InputError);
}

TEST(PoseAverage, RotationsAveragedInTheLieAlgebra) {
  // Two rotations +-a about one axis around a base: the mean is the base.
  const Eigen::Matrix3d base = recon::ExpSO3({0.3, -1.2, 2.0});
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  const std::vector<Eigen::Matrix3d> r = {base * recon::ExpSO3(0.4 * axis),
                                          base * recon::ExpSO3(-0.4 * axis)};
  const Eigen::Matrix3d mean = AverageRotations(r, {1, 1}, r[0]);
  EXPECT_LT(recon::LogSO3(mean.transpose() * base).norm(), 1e-9);
  // Weights 3:1 put it at a quarter of the way from the heavier one: +0.4 - 0.8/4 = 0.2.
  const Eigen::Matrix3d weighted = AverageRotations(r, {3, 1}, r[1]);
  EXPECT_LT(recon::LogSO3(weighted.transpose() * base * recon::ExpSO3(0.2 * axis)).norm(), 1e-9);
}

TEST(PoseAverage, VarianceWeightedAverageIsEquationEleven) {
  const auto constant = [](const Eigen::Vector3d& p) {
    std::vector<io::StampedPose> poses;
    for (int k = 0; k <= 10; ++k) {
      io::StampedPose pose{k * 100'000'000LL, Eigen::Isometry3d::Identity()};
      pose.world_from_body.translation() = p;
      poses.push_back(pose);
    }
    return io::Trajectory(poses);
  };
  const std::vector<PoseSource> sources = {{"a", "a", constant({1, 0, 0})},
                                           {"b", "b", constant({0, 2, 0})}};
  // s_a = 0.1, s_b = 0.2: weights 100 and 25, x = (100 a + 25 b) / 125.
  const std::vector<SourceNoise> noise = {{0.1, 0.01}, {0.2, 0.01}};
  const io::Trajectory average = VarianceWeightedAverage(sources, noise, {250'000'000});
  ASSERT_EQ(average.size(), 1u);
  EXPECT_NEAR(
      (average.poses()[0].world_from_body.translation() - Eigen::Vector3d(0.8, 0.4, 0)).norm(), 0,
      1e-12);
  // No source covers this time: no pose.
  EXPECT_TRUE(VarianceWeightedAverage(sources, noise, {5'000'000'000}).empty());
}

}  // namespace
}  // namespace flue::fusion

namespace flue::fusion {
namespace {

TEST(Fuse, EstimatesALaserClockOffset) {
  SensorFlightOptions o;
  o.speed_mps = 0.3;
  o.overlap = 0.8;
  o.seed = 4;
  const SensorFlight f = io::testing::SimulateSensorFlight(o);
  FusionInput input = Input(f);
  // The laser's stamps 40 ms late: the offset that puts them on the IMU's clock is -0.04 s.
  std::vector<io::StampedPose> late = f.sources.laser.poses();
  for (io::StampedPose& p : late) p.t_ns += 40'000'000;
  input.sources[0].poses = io::Trajectory(late);
  const FusionResult plain = Fuse(input, {});
  input.sources[0].estimate_time_offset = true;
  const FusionResult r = Fuse(input, {});
  std::printf(
      "laser 40 ms late: offset found %.2f ms; fused ATE %.4f m (%.4f m without), yaw "
      "max %.2f deg (%.2f)\n",
      r.sources[0].time_offset_s * 1e3, CompareWithTruth(r.fused, f.truth).ate_rmse_m,
      CompareWithTruth(plain.fused, f.truth).ate_rmse_m,
      CompareWithTruth(r.fused, f.truth).yaw_max_deg,
      CompareWithTruth(plain.fused, f.truth).yaw_max_deg);
  EXPECT_TRUE(r.sources[0].time_offset_estimated);
  EXPECT_NEAR(r.sources[0].time_offset_s, -0.04, 0.003);
  EXPECT_EQ(r.sources[2].time_offset_s, 0);
  EXPECT_LT(CompareWithTruth(r.fused, f.truth).ate_rmse_m,
            CompareWithTruth(plain.fused, f.truth).ate_rmse_m);
}

}  // namespace
}  // namespace flue::fusion
