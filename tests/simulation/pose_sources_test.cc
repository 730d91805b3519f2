// The simulated pose sources (simulation/pose_sources.h) against the path they
// observe: their rates, noise, the laser's episodes, the VO's drift, the tags' ceiling.

#include "simulation/pose_sources.h"

#include <cmath>

#include <gtest/gtest.h>

#include "io/error.h"
#include "simulation/chimney_defects.h"
#include "simulation/chimney_presets.h"

namespace flue::sim {
namespace {

constexpr std::int64_t kStartNs = 1'000'000'000'000;

struct Flight {
  Chimney chimney{PresetParams("mockup"), GenerateDefects(PresetParams("mockup"), 0, 1)};
  HelixPath path{chimney, [] {
                   HelixOptions o;
                   o.speed_mps = 0.15;
                   o.overlap = 0.8;
                   return o;
                 }()};
  double duration_s = path.DurationS();
};

double Yaw(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

double YawErrorDeg(const HelixPath& path, const io::StampedPose& row) {
  const double t = (row.t_ns - kStartNs) * 1e-9;
  return std::remainder(Yaw(row.world_from_body.linear()) - Yaw(path.WorldFromBody(t).linear()),
                        2 * M_PI) *
         180 / M_PI;
}

TEST(PoseSources, SameSeedSameRowsOtherSeedOthers) {
  const Flight f;
  const SimulatedPoseSources a = SimulatePoseSources(f.path, kStartNs, 20, 0, {}, 7);
  const SimulatedPoseSources b = SimulatePoseSources(f.path, kStartNs, 20, 0, {}, 7);
  const SimulatedPoseSources c = SimulatePoseSources(f.path, kStartNs, 20, 0, {}, 8);
  ASSERT_EQ(a.laser.size(), b.laser.size());
  for (std::size_t i = 0; i < a.laser.size(); ++i) {
    EXPECT_EQ(a.laser.poses()[i].world_from_body.matrix(),
              b.laser.poses()[i].world_from_body.matrix());
  }
  EXPECT_NE(a.vo.poses().back().world_from_body.translation(),
            c.vo.poses().back().world_from_body.translation());
}

TEST(PoseSources, LaserHasItsRateNoiseAndYawEpisodes) {
  const Flight f;
  const PoseSourcesOptions o;
  const SimulatedPoseSources s = SimulatePoseSources(f.path, kStartNs, f.duration_s, 0, o, 1);
  EXPECT_NEAR(static_cast<double>(s.laser.size()), f.duration_s * o.laser.rate_hz, 1.5);
  ASSERT_FALSE(s.laser_episodes.empty());
  double quiet2 = 0;
  std::size_t quiet = 0;
  for (const io::StampedPose& row : s.laser.poses()) {
    const double t = (row.t_ns - kStartNs) * 1e-9;
    const double error = YawErrorDeg(f.path, row);
    bool near = false;
    for (const YawEpisode& e : s.laser_episodes) {
      near = near || (t > e.start_s - 0.1 && t < e.end_s + 0.1);
      if (t > e.start_s + o.laser.episode_ramp_s && t < e.end_s - o.laser.episode_ramp_s) {
        EXPECT_NEAR(error, e.yaw_deg, 2.5) << t;  // 5 sigma of the 0.5 deg yaw noise
      }
    }
    if (!near) quiet2 += error * error, ++quiet;
  }
  for (const YawEpisode& e : s.laser_episodes) {
    EXPECT_GE(std::abs(e.yaw_deg), 5.0);
    EXPECT_LE(std::abs(e.yaw_deg), 10.0);
    EXPECT_GE(e.end_s - e.start_s, 2.0);
    EXPECT_LE(e.end_s - e.start_s, 6.0);
  }
  EXPECT_NEAR(std::sqrt(quiet2 / static_cast<double>(quiet)), 0.5, 0.1);  // yaw noise, deg
}

TEST(PoseSources, TagsStopAboveTheirHeightAndVoDrifts) {
  const Flight f;
  PoseSourcesOptions o;
  o.tags.max_height_m = 2.0;
  const SimulatedPoseSources s = SimulatePoseSources(f.path, kStartNs, f.duration_s, 0, o, 1);
  ASSERT_GT(s.tags.size(), 50u);
  double error2 = 0;
  for (const io::StampedPose& row : s.tags.poses()) {
    const Eigen::Isometry3d truth = f.path.WorldFromBody((row.t_ns - kStartNs) * 1e-9);
    EXPECT_LE(truth.translation().z(), 2.0);
    error2 += (row.world_from_body.translation() - truth.translation()).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(error2 / (3.0 * static_cast<double>(s.tags.size()))), 0.01, 0.002);
  EXPECT_GT(f.path.WorldFromBody(f.duration_s).translation().z(), 2.5);  // lost up there
  // VO starts on the truth and walks away from it.
  const auto error_at = [&](std::size_t i) {
    const io::StampedPose& row = s.vo.poses()[i];
    return (row.world_from_body.translation() -
            f.path.WorldFromBody((row.t_ns - kStartNs) * 1e-9).translation())
        .norm();
  };
  EXPECT_LT(error_at(0), 1e-12);
  EXPECT_GT(error_at(s.vo.size() - 1), 0.02);
  EXPECT_NEAR(static_cast<double>(s.vo.size()), f.duration_s * o.vo.rate_hz, 1.5);
}

TEST(PoseSources, BadOptionsAreRefused) {
  const Flight f;
  PoseSourcesOptions o;
  o.laser.rate_hz = 0;
  EXPECT_FALSE(o.Check().empty());
  o = {};
  o.laser.episode_min_s = 0.1;  // shorter than its ramps
  EXPECT_FALSE(o.Check().empty());
  EXPECT_THROW(SimulatePoseSources(f.path, 0, 10, 0, o, 1), InputError);
}

}  // namespace
}  // namespace flue::sim
