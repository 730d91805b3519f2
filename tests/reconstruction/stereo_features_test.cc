#include "reconstruction/stereo_features.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "io/dataset.h"
#include "io/pose_file.h"
#include "simulation/chimney.h"
#include "simulation/renderer.h"
#include "simulation/simulator.h"
#include "tests/support/flight_fixture.h"

namespace flue::recon {
namespace {

// Stereo points of simulated frames against the true wall: each point's
// range along its ray equals the distance to where the true ray meets the wall.
// Also with SGBM at half size (sgbm_level 1): the features' disparities are
// refined at full size, so they must lie on the wall as well; the dense
// points, taken from SGBM as they are, within 1.5x the full size's error.
class StereoLevels : public ::testing::TestWithParam<int> {};

TEST_P(StereoLevels, TriangulatedPointsLieOnTheTrueWall) {
  StereoFeatureOptions options;
  options.sgbm_level = GetParam();
  io::testing::TempDir dir;
  const io::testing::SimulatedFlight sim_flight =
      io::testing::SimulateMockup(dir / "flight", 640, 400, 4);
  const io::Dataset& flight = sim_flight.flight;
  const io::Trajectory& truth = sim_flight.truth;
  const io::StereoRig rig = *flight.Rig();
  const io::StereoRectification rect = io::RectifyStereo(rig, {});
  const sim::Chimney chimney(sim::PresetParams("mockup"), {});
  std::vector<double> errors, dense_errors;
  std::size_t features = 0;
  for (const io::StereoPair& pair : flight.stereo_pairs) {
    const StereoFeatures f =
        ExtractStereoFeatures(flight.cameras[0].frames.Load(pair.frame0),
                              flight.cameras[1].frames.Load(pair.frame1), rig, rect, options);
    features += f.size();
    const std::int64_t t = flight.cameras[0].frames.frames()[pair.frame0].t_ns;
    const Eigen::Isometry3d world_from_cam0 = truth.At(t, 1'000'000'000).world_from_body *
                                              flight.cameras[0].calibration.cam_from_body.inverse();
    for (std::size_t i = 0; i < f.size(); ++i) {
      const Eigen::Vector3d ray = world_from_cam0.linear() * f.point_cam0[i].normalized();
      const auto hit = chimney.Intersect(world_from_cam0.translation(), ray);
      if (!hit) continue;
      errors.push_back(std::abs(f.point_cam0[i].norm() - hit->range_m));
    }
    for (const Eigen::Vector3d& p : f.dense_cam0) {
      const auto hit =
          chimney.Intersect(world_from_cam0.translation(), world_from_cam0.linear() * p.normalized());
      if (hit) dense_errors.push_back(std::abs(p.norm() - hit->range_m));
    }
  }
  ASSERT_GT(errors.size(), 200u);
  ASSERT_GT(dense_errors.size(), 200u);
  std::sort(errors.begin(), errors.end());
  std::sort(dense_errors.begin(), dense_errors.end());
  const double median = errors[errors.size() / 2], p90 = errors[errors.size() * 9 / 10];
  const double dense_median = dense_errors[dense_errors.size() / 2];
  std::printf(
      "stereo, SGBM at level %d: %zu points in %zu pairs, range error median %.1f mm, p90 %.1f "
      "mm; %zu dense points, median %.1f mm\n",
      GetParam(), features, flight.stereo_pairs.size(), 1000 * median, 1000 * p90,
      dense_errors.size(), 1000 * dense_median);
  // 640x400: 1 px of disparity is ~4 cm of depth at 1.5 m.
  EXPECT_LT(median, 0.008);
  EXPECT_LT(p90, 0.025);
  EXPECT_GT(features, 4u * 150u);
  // Measured: dense median 8.3 mm at full size, 12.7 mm at half.
  EXPECT_LT(dense_median, GetParam() == 0 ? 0.012 : 0.018);
}

INSTANTIATE_TEST_SUITE_P(StereoFeatures, StereoLevels, ::testing::Values(0, 1));

// A grown rectification's features against the true wall: corners outside its
// core (with a 1 px margin), and the range errors of the mesh points in the
// grown border (8 px beyond the core) and of the features.
struct GrownCheck {
  std::size_t corners_outside_core = 0;
  std::vector<double> border_errors, feature_errors;
  void Add(const StereoFeatures& f, const io::StereoRectification& grown,
           const Eigen::Isometry3d& world_from_cam0, const sim::Chimney& chimney) {
    const auto in_core = [&](const Eigen::Vector3d& in_cam0, double margin) {
      const auto px = grown.rectified.Project(grown.rect0_from_cam0 * in_cam0);
      const cv::Rect& c = grown.core;
      return px && px->x() >= c.x - margin && px->y() >= c.y - margin &&
             px->x() <= c.x + c.width - 1 + margin && px->y() <= c.y + c.height - 1 + margin;
    };
    const auto error = [&](const Eigen::Vector3d& p, std::vector<double>& errors) {
      const auto hit = chimney.Intersect(world_from_cam0.translation(),
                                         world_from_cam0.linear() * p.normalized());
      if (hit) errors.push_back(std::abs(p.norm() - hit->range_m));
    };
    for (const Eigen::Vector3d& p : f.point_cam0) {
      corners_outside_core += in_core(p, 1) ? 0 : 1;
      error(p, feature_errors);
    }
    for (const Eigen::Vector3d& p : f.dense_cam0)
      if (!in_core(p, -8)) error(p, border_errors);
  }
  static double Median(std::vector<double> v) {
    if (v.empty()) return 1e9;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
};

// A rectification grown to cover the input (as the fast map uses): corners come
// from its core (the plain image) only, while the dense points reach into the
// lens's distorted border and lie on the true wall there as well.
TEST(StereoFeatures, AGrownRectificationMeshesTheBorderButTracksOnlyTheCore) {
  io::testing::TempDir dir;
  const io::testing::SimulatedFlight sim_flight =
      io::testing::SimulateMockup(dir / "flight", 640, 400, 4);
  const io::Dataset& flight = sim_flight.flight;
  const io::StereoRig rig = *flight.Rig();
  const io::StereoRectification plain = io::RectifyStereo(rig, {});
  const io::StereoRectification grown = io::RectifyStereo(rig, {.cover_input = true});
  ASSERT_GT(grown.rectified.width(), plain.rectified.width());
  const sim::Chimney chimney(sim::PresetParams("mockup"), {});
  std::size_t plain_dense = 0;
  GrownCheck check;
  for (const io::StereoPair& pair : flight.stereo_pairs) {
    const cv::Mat image0 = flight.cameras[0].frames.Load(pair.frame0);
    const cv::Mat image1 = flight.cameras[1].frames.Load(pair.frame1);
    plain_dense += ExtractStereoFeatures(image0, image1, rig, plain, {}).dense_cam0.size();
    const std::int64_t t = flight.cameras[0].frames.frames()[pair.frame0].t_ns;
    check.Add(ExtractStereoFeatures(image0, image1, rig, grown, {}), grown,
              sim_flight.truth.At(t, 1'000'000'000).world_from_body *
                  flight.cameras[0].calibration.cam_from_body.inverse(),
              chimney);
  }
  EXPECT_EQ(check.corners_outside_core, 0u);
  ASSERT_GT(check.border_errors.size(), 100u);
  const double median = GrownCheck::Median(check.border_errors);
  std::printf(
      "grown rectification: %zu dense points beyond the core (plain: %zu in all), range "
      "error median %.1f mm\n",
      check.border_errors.size(), plain_dense, 1000 * median);
  EXPECT_LT(median, 0.012);
}

// Rigs from elsewhere: upright cameras with cam1 below or above cam0 (the
// baseline along image y, rectified to columns), left or right of it (rows);
// above and left, the images are mirrored for SGBM. Rendered by the
// simulator's ray caster in the mock-up.
TEST(StereoFeatures, RigsOfOtherLayoutsKeepCornersInTheCoreAndMeshTheBorder) {
  const sim::Chimney chimney(sim::PresetParams("mockup"), {});
  const io::Camera camera(640, 400, {383, 383, 321.5, 198.5}, io::DistortionModel::kRadTan,
                          {-0.12, 0.045, 2e-4, -1e-4});
  // Looking at the wall along world +x from 0.3 m off the axis: x right
  // (world -y), y down (world -z).
  Eigen::Isometry3d world_from_cam0 = Eigen::Isometry3d::Identity();
  world_from_cam0.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  world_from_cam0.translation() = Eigen::Vector3d(0.3, 0.1, 2.2);
  const sim::RayTable rays(camera);
  sim::ImageFormation formation;
  const auto render = [&](const Eigen::Isometry3d& world_from_cam, std::uint64_t key) {
    return sim::ToSensorImage(
        sim::RenderLinear(chimney, rays, [&](double) { return world_from_cam; }, formation, {}),
        formation, key);
  };
  const cv::Mat image0 = render(world_from_cam0, 1);
  const std::pair<const char*, Eigen::Vector3d> layouts[] = {{"below", {0, 0.2, 0}},
                                                             {"above", {0, -0.2, 0}},
                                                             {"left of", {-0.2, 0, 0}},
                                                             {"right of", {0.2, 0, 0}}};
  for (const auto& [where, cam1_centre] : layouts) {
    io::StereoRig rig{camera, camera, Eigen::Isometry3d::Identity()};
    rig.cam1_from_cam0.translation() = -cam1_centre;
    const cv::Mat image1 = render(world_from_cam0 * rig.cam1_from_cam0.inverse(), 2);
    const io::StereoRectification grown = io::RectifyStereo(rig, {.cover_input = true});
    ASSERT_EQ(grown.axis,
              cam1_centre.y() != 0 ? io::DisparityAxis::kColumns : io::DisparityAxis::kRows);
    ASSERT_GT(grown.rectified.height(), 400);
    const StereoFeatures f = ExtractStereoFeatures(image0, image1, rig, grown, {});
    GrownCheck check;
    check.Add(f, grown, world_from_cam0, chimney);
    std::printf(
        "upright rig, cam1 %s cam0: %zu features (range error median %.1f mm), %zu dense points "
        "beyond the core (median %.1f mm)\n",
        where, f.size(), 1000 * GrownCheck::Median(check.feature_errors),
        check.border_errors.size(), 1000 * GrownCheck::Median(check.border_errors));
    EXPECT_GT(f.size(), 150u);
    EXPECT_EQ(check.corners_outside_core, 0u);
    EXPECT_LT(GrownCheck::Median(check.feature_errors), 0.008);
    EXPECT_GT(check.border_errors.size(), 50u);
    EXPECT_LT(GrownCheck::Median(check.border_errors), 0.012);
  }
}

}  // namespace
}  // namespace flue::recon
