#include "reconstruction/stereo_inertial_tracking.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "io/error.h"
#include "io/pose_file.h"
#include "reconstruction/fast_map.h"
#include "reconstruction/trajectory_error.h"
#include "simulation/simulator.h"
#include "tests/support/flight_fixture.h"

namespace flue::recon {
namespace {

// A simulated flight loaded without its pose file (the prior must come from
// the images and the IMU), with its true trajectory.
io::testing::SimulatedFlight Simulate(const std::string& dir, const std::string& preset, int frames,
                                      double speed_mps = 0) {
  sim::SimulateOptions s;
  s.preset = preset;
  s.out_dir = dir;
  s.frames = frames;
  s.width = 640;
  s.height = 400;
  s.speed_mps = speed_mps;
  s.mesh_spacing_m = 0;
  sim::Simulate(s);
  io::DatasetOptions d;
  d.root = dir;
  d.poses_path = "none";
  return {dir, io::LoadDataset(d), io::ReadPoseFile(dir + "/ground_truth/trajectory.csv")};
}

// Metric: RMSE of the keyframes' body positions against the true ones at the
// same times, after Horn's rigid alignment (no scale: it comes from the baseline).
TrajectoryError KeyframeError(const io::Dataset& flight, const std::vector<Keyframe>& keyframes,
                              const io::Trajectory& truth, bool prior) {
  const Eigen::Isometry3d cam0_from_body = flight.cameras[0].calibration.cam_from_body;
  std::vector<Eigen::Vector3d> estimate, reference;
  for (const Keyframe& k : keyframes) {
    const Eigen::Isometry3d& pose = prior ? k.prior_world_from_cam0 : k.world_from_cam0;
    estimate.push_back((pose * cam0_from_body).translation());
    reference.push_back(truth.At(k.t_ns, 1'000'000'000).world_from_body.translation());
  }
  return AbsoluteTrajectoryError(estimate, reference);
}

// The angle between the map's z and the true up, after the alignment, degrees.
double TiltDeg(const TrajectoryError& e) {
  const Eigen::Vector3d up = e.truth_from_estimate.linear() * Eigen::Vector3d::UnitZ();
  return std::acos(std::min(1.0, up.z())) * 180 / M_PI;
}

// The largest rotation of the true body between consecutive frames, degrees.
double LargestTurnDeg(const io::Dataset& flight, const io::Trajectory& truth) {
  double largest = 0;
  const auto& frames = flight.cameras[0].frames.frames();
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const Eigen::Matrix3d a = truth.At(frames[i - 1].t_ns, 1'000'000'000).world_from_body.linear();
    const Eigen::Matrix3d b = truth.At(frames[i].t_ns, 1'000'000'000).world_from_body.linear();
    largest = std::max(largest, Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / M_PI);
  }
  return largest;
}

struct TrackedMap {
  double prior_ate_m = 0, ate_m = 0, tilt_deg = 0;
  FastMapSummary summary;
};

TrackedMap Map(const io::testing::SimulatedFlight& sim, bool use_imu) {
  FastMapOptions options;
  options.use_imu = use_imu;
  const FastMap map = BuildFastMap(sim.flight, options);
  const TrajectoryError refined = KeyframeError(sim.flight, map.keyframes, sim.truth, false);
  TrackedMap r{KeyframeError(sim.flight, map.keyframes, sim.truth, true).rmse_m, refined.rmse_m,
               TiltDeg(refined), map.summary};
  const StereoInertialSummary& t = *map.summary.tracking;
  std::printf(
      "%s: %zu of %zu pairs tracked (%zu lost, %.0f inliers each), %zu keyframes, %zu IMU "
      "factors, gravity refined by %.2f deg; ATE (keyframe body positions, Horn, rmse): "
      "tracked %.2f mm, refined %.2f mm; the map's z %.2f deg from up\n",
      map.summary.prior.c_str(), t.tracked, t.pairs, t.lost.size(), t.mean_inliers,
      map.summary.keyframes, map.summary.bundle.imu_factors, map.summary.bundle.gravity_tilt_deg,
      1000 * r.prior_ate_m, 1000 * r.ate_m, r.tilt_deg);
  return r;
}

// Issue 23: without a pose file, ATE <= 1 cm on the mock-up.
TEST(StereoInertial, MockupWithoutPosesWithinOneCentimetre) {
  io::testing::TempDir dir;
  const auto sim = Simulate(dir / "flight", "mockup", 80);
  EXPECT_TRUE(sim.flight.trajectory.empty());
  const TrackedMap r = Map(sim, true);
  EXPECT_EQ(r.summary.prior, "imu+stereo tracking");
  EXPECT_GT(r.summary.bundle.imu_factors, 10u);
  EXPECT_LE(r.ate_m, 0.01);
  // The inliers' reprojection RMS (what flue fast prints), not the poses
  // pass's RMS with its outliers still in.
  EXPECT_GT(r.summary.bundle.inlier_rms_px, 0);
  EXPECT_LT(r.summary.bundle.inlier_rms_px, 0.5);
  // Gravity from the IMU: the map's z is up (the accelerometer's mean alone is
  // off by the helix's centripetal 0.8 m/s^2, about 5 deg).
  EXPECT_LE(r.tilt_deg, 0.5);
}

// Issue 23: without a pose file, ATE <= 2 cm on the industrial chimney.
TEST(StereoInertial, IndustrialWithoutPosesWithinTwoCentimetres) {
  io::testing::TempDir dir;
  const auto sim = Simulate(dir / "flight", "industrial", 80);
  const TrackedMap r = Map(sim, true);
  EXPECT_LE(r.ate_m, 0.02);
}

// Real flights turn at up to 166 deg/s (17 deg between frames at 10 Hz): the
// mock-up's tight helix (0.3 m radius) flown at 1.05 m/s turns that fast, and
// the gyro's prediction keeps every pair tracked.
TEST(StereoInertial, FastRotationIsTrackedByTheGyro) {
  io::testing::TempDir dir;
  const auto sim = Simulate(dir / "flight", "mockup", 60, 1.05);
  const double turn_deg = LargestTurnDeg(sim.flight, sim.truth);
  std::printf("largest turn between frames: %.1f deg\n", turn_deg);
  ASSERT_GE(turn_deg, 16.0);
  const TrackedMap r = Map(sim, true);
  EXPECT_TRUE(r.summary.tracking->lost.empty()) << r.summary.tracking->lost.front();
  EXPECT_LE(r.ate_m, 0.01);
}

// --no-imu: the stereo pair alone, constant-velocity prediction.
TEST(StereoInertial, StereoAloneTracksTheMockup) {
  io::testing::TempDir dir;
  const auto sim = Simulate(dir / "flight", "mockup", 80);
  const TrackedMap r = Map(sim, false);
  EXPECT_EQ(r.summary.prior, "stereo tracking (no IMU)");
  EXPECT_EQ(r.summary.bundle.imu_factors, 0u);
  // Measured 3.1 mm (tracked 15.7 mm); with the IMU 0.79 mm on the same flight.
  EXPECT_LE(r.ate_m, 0.01);
}

TEST(StereoInertial, NeitherPosesNorImuIsAClearError) {
  io::testing::TempDir dir;
  io::testing::SimulatedFlight sim =
      io::testing::SimulateMockup(dir / "flight", 320, 200, 3, "none");
  sim.flight.imu.reset();
  try {
    BuildFastMap(sim.flight, {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("neither poses nor an IMU"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("--no-imu"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flue::recon
