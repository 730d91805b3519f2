#include "reconstruction/stereo_features.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "../io/flight_fixture.h"
#include "io/dataset.h"
#include "io/pose_file.h"
#include "simulation/chimney.h"
#include "simulation/simulator.h"

namespace flue::recon {
namespace {

// Stereo points of simulated frames against the true wall: each point's
// range along its ray equals the distance to where the true ray meets the wall.
TEST(StereoFeatures, TriangulatedPointsLieOnTheTrueWall) {
  io::testing::TempDir dir;
  const io::testing::SimulatedFlight sim_flight =
      io::testing::SimulateMockup(dir / "flight", 640, 400, 4);
  const io::Dataset& flight = sim_flight.flight;
  const io::Trajectory& truth = sim_flight.truth;
  const io::StereoRig rig = *flight.Rig();
  const io::StereoRectification rect = io::RectifyStereo(rig, {});
  const sim::Chimney chimney(sim::PresetParams("mockup"), {});
  std::vector<double> errors;
  std::size_t features = 0;
  for (const io::StereoPair& pair : flight.stereo_pairs) {
    const StereoFeatures f =
        ExtractStereoFeatures(flight.cameras[0].frames.Load(pair.frame0),
                              flight.cameras[1].frames.Load(pair.frame1), rig, rect, {});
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
  }
  ASSERT_GT(errors.size(), 200u);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2], p90 = errors[errors.size() * 9 / 10];
  std::printf("stereo: %zu points in %zu pairs, range error median %.1f mm, p90 %.1f mm\n",
              features, flight.stereo_pairs.size(), 1000 * median, 1000 * p90);
  // 640x400: 1 px of disparity is ~4 cm of depth at 1.5 m.
  EXPECT_LT(median, 0.008);
  EXPECT_LT(p90, 0.025);
  EXPECT_GT(features, 4u * 150u);
}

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
  std::size_t plain_dense = 0, outside_core = 0, corners_outside_core = 0;
  std::vector<double> border_errors;
  for (const io::StereoPair& pair : flight.stereo_pairs) {
    const cv::Mat image0 = flight.cameras[0].frames.Load(pair.frame0);
    const cv::Mat image1 = flight.cameras[1].frames.Load(pair.frame1);
    plain_dense += ExtractStereoFeatures(image0, image1, rig, plain, {}).dense_cam0.size();
    const StereoFeatures f = ExtractStereoFeatures(image0, image1, rig, grown, {});
    const std::int64_t t = flight.cameras[0].frames.frames()[pair.frame0].t_ns;
    const Eigen::Isometry3d world_from_cam0 =
        sim_flight.truth.At(t, 1'000'000'000).world_from_body *
        flight.cameras[0].calibration.cam_from_body.inverse();
    const auto in_core = [&](const Eigen::Vector3d& in_cam0, double margin) {
      const auto px = grown.rectified.Project(grown.rect0_from_cam0 * in_cam0);
      const cv::Rect& c = grown.core;
      return px && px->x() >= c.x - margin && px->y() >= c.y - margin &&
             px->x() <= c.x + c.width - 1 + margin && px->y() <= c.y + c.height - 1 + margin;
    };
    for (const Eigen::Vector3d& p : f.point_cam0) corners_outside_core += in_core(p, 1) ? 0 : 1;
    for (const Eigen::Vector3d& p : f.dense_cam0) {
      if (in_core(p, -8)) continue;
      ++outside_core;
      const auto hit = chimney.Intersect(world_from_cam0.translation(),
                                         world_from_cam0.linear() * p.normalized());
      if (hit) border_errors.push_back(std::abs(p.norm() - hit->range_m));
    }
  }
  EXPECT_EQ(corners_outside_core, 0u);
  ASSERT_GT(border_errors.size(), 100u);
  std::sort(border_errors.begin(), border_errors.end());
  const double median = border_errors[border_errors.size() / 2];
  std::printf(
      "grown rectification: %zu dense points beyond the core (plain: %zu in all), range "
      "error median %.1f mm\n",
      outside_core, plain_dense, 1000 * median);
  EXPECT_LT(median, 0.012);
}

}  // namespace
}  // namespace flue::recon
