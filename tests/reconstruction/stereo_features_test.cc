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

}  // namespace
}  // namespace flue::recon
