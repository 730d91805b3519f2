#include "reconstruction/fast_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "io/error.h"
#include "io/pose_file.h"
#include "pipeline/wall_orthoimage.h"
#include "reconstruction/height_field_mesh.h"
#include "reconstruction/trajectory_error.h"
#include "simulation/chimney.h"
#include "simulation/simulator.h"
#include "tests/support/defect_contrast.h"
#include "tests/support/flight_fixture.h"
#include "tests/support/wall_truth.h"

namespace flue::recon {
namespace {

// Body positions at the keyframes against the true trajectory, after Horn alignment.
TrajectoryError KeyframeError(const io::Dataset& flight, const FastMap& map,
                              const std::vector<Eigen::Isometry3d>& world_from_cam0,
                              const io::Trajectory& truth) {
  const Eigen::Isometry3d cam0_from_body = flight.cameras[0].calibration.cam_from_body;
  std::vector<Eigen::Vector3d> estimate, reference;
  for (std::size_t k = 0; k < map.keyframes.size(); ++k) {
    estimate.push_back((world_from_cam0[k] * cam0_from_body).translation());
    reference.push_back(
        truth.At(map.keyframes[k].t_ns, 1'000'000'000).world_from_body.translation());
  }
  return AbsoluteTrajectoryError(estimate, reference);
}

// The completeness metric's point-to-triangle distance against the nearest of
// a fine barycentric sampling of the triangle, for points around each vertex,
// edge and the face.
TEST(WallTruth, PointTriangleDistanceMatchesASampledTriangle) {
  const Eigen::Vector3d a(0, 0, 0), b(0.03, 0.002, 0), c(0.004, 0.028, 0.006);
  std::vector<Eigen::Vector3d> samples;
  const int n = 400;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j)
      samples.push_back(a + (b - a) * i / double(n) + (c - a) * j / double(n));
  for (double u = -0.5; u <= 1.5; u += 0.25)
    for (double v = -0.5; v <= 1.5; v += 0.25)
      for (const double h : {-0.02, 0.0, 0.01}) {
        const Eigen::Vector3d p =
            a + (b - a) * u + (c - a) * v + h * (b - a).cross(c - a).normalized();
        double nearest = 1e9;
        for (const Eigen::Vector3d& s : samples) nearest = std::min(nearest, (s - p).norm());
        EXPECT_NEAR(io::testing::PointTriangleDistance(p, a, b, c), nearest, 1e-4)
            << u << " " << v << " " << h;
      }
  // A degenerate (collinear) triangle: the nearest of its vertices or less.
  EXPECT_LE(io::testing::PointTriangleDistance({0.01, 0.01, 0}, a, b, 2 * b), 0.0101);
}

// The whole mock-up helix at 640x400: the onboard estimate (yaw misregistration,
// 2 Hz noise, drift) against the map after each bundle-adjustment pass.
TEST(FastMap, BundleAdjustmentBeatsTheOnboardEstimateOnTheMockup) {
  io::testing::TempDir dir;
  const io::testing::SimulatedFlight sim_flight =
      io::testing::SimulateMockup(dir / "flight", 640, 400);
  const io::Dataset& flight = sim_flight.flight;
  const io::Trajectory& truth = sim_flight.truth;
  const FastMap map = BuildFastMap(flight, {});
  const FastMapSummary& m = map.summary;
  std::size_t loops = 0;
  for (const KeyframeLink& l : m.tracks.links) loops += l.loop ? 1 : 0;
  std::printf(
      "fast map: %zu keyframes of %zu pairs, %zu tracks, %zu links (%zu loops), "
      "features %.2f s, matching %.2f s, bundle %.2f s\n",
      m.keyframes, m.pairs, map.tracks.size(), m.tracks.links.size(), loops, m.seconds_features,
      m.seconds_matching, m.seconds_bundle);
  std::vector<Eigen::Isometry3d> prior;
  for (const Keyframe& k : map.keyframes) prior.push_back(k.prior_world_from_cam0);
  const TrajectoryError onboard = KeyframeError(flight, map, prior, truth);
  std::printf("ATE (Horn, no scale, rmse): onboard %.1f mm\n", 1000 * onboard.rmse_m);
  ASSERT_GE(m.bundle.passes.size(), 3u);  // a fourth: the intrinsics trial gained
  std::vector<double> ate;
  for (const BundlePass& p : m.bundle.passes) {
    ate.push_back(KeyframeError(flight, map, p.world_from_cam0, truth).rmse_m);
    std::printf("  after %s: reprojection rms %.3f -> %.3f px, %d iterations, ATE %.1f mm\n",
                p.name.c_str(), p.initial_rms_px, p.final_rms_px, p.iterations, 1000 * ate.back());
  }
  EXPECT_LT(m.bundle.passes.back().final_rms_px, 0.5);
  EXPECT_LT(m.bundle.inlier_rms_px, 0.5);
  EXPECT_GT(m.bundle.inlier_rms_px, 0);
  EXPECT_GE(loops, 1u);  // the helix's turns overlap
  // What the map ends with: the intrinsics pass is kept only when it gains.
  std::vector<Eigen::Isometry3d> final_poses;
  for (const Keyframe& k : map.keyframes) final_poses.push_back(k.world_from_cam0);
  const double final_ate = KeyframeError(flight, map, final_poses, truth).rmse_m;
  std::printf("  final: ATE %.1f mm (%.2f x onboard), intrinsics pass %s\n", 1000 * final_ate,
              final_ate / onboard.rmse_m, m.bundle.intrinsics_refined ? "kept" : "undone");
  // The issue asks for <= 0.3 x onboard and <= 2 cm; measured 3.4 mm (0.12 x); 3.1 mm
  // before the simulator's sensor noise came from other random numbers.
  EXPECT_LE(final_ate, 0.02);
  EXPECT_LE(final_ate, 0.3 * onboard.rmse_m);
  // With the calibration exact (as simulated), refining intrinsics must not hurt.
  EXPECT_LE(final_ate, ate[1] * 1.1);

  // The height-field mesh of all keyframes' dense (SGBM) stereo points, in the
  // true frame.
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> colours;
  for (const Keyframe& k : map.keyframes)
    for (std::size_t i = 0; i < k.features.dense_cam0.size(); ++i) {
      points.push_back(k.world_from_cam0 * k.features.dense_cam0[i]);
      colours.push_back(k.features.dense_rgb[i]);
    }
  HeightFieldMeshSummary hs;
  const io::Mesh mesh = HeightFieldMesh(points, colours, {}, &hs);
  const Eigen::Isometry3d truth_from_map =
      KeyframeError(flight, map, m.bundle.passes.back().world_from_cam0, truth).truth_from_estimate;
  const Eigen::Isometry3d body_from_cam0 = flight.cameras[0].calibration.cam_from_body.inverse();
  std::vector<Eigen::Isometry3d> true_world_from_cam0;
  for (const Keyframe& k : map.keyframes)
    true_world_from_cam0.push_back(truth.At(k.t_ns, 1'000'000'000).world_from_body *
                                   body_from_cam0);
  const io::testing::WallAccuracy accuracy =
      io::testing::MockupWallAccuracy(mesh, truth_from_map, *flight.Rig(), true_world_from_cam0);
  const double mean_mm = accuracy.mean_mm, completeness = accuracy.completeness;
  const std::size_t seen = accuracy.seen;
  std::printf(
      "height-field mesh: %zu points -> %zu vertices, %zu faces in %.2f s; mean distance to "
      "the true wall %.1f mm; completeness %.2f %% of %zu seen samples (%.2f %% within 3 cm of "
      "a vertex)\n",
      points.size(), mesh.vertices.size(), mesh.faces.size(), hs.seconds, mean_mm,
      100 * completeness, seen, 100 * accuracy.completeness_at_vertices);
  // The issue asks for <= 10 mm (measured 5.7) and >= 95 % completeness of the
  // seen wall within 3 cm of the mesh (measured 96.4 %; 95.3 % within 3 cm of a
  // vertex). It was 56 % before SGBM's empty band was padded away, its prefilter
  // cap raised and its images flat-fielded, 95.1 % (93.8 % of vertices) before
  // the rectification grew to cover the lens's border and the mesh points
  // became block medians. Most of what is missing is the recessed plain door
  // (3.4 % of the seen wall), which SGBM carries at the wall's depth.
  EXPECT_LE(mean_mm, 10.0);
  EXPECT_GE(completeness, 0.95);

  // Issue 6 asks that carved-out bricks (>= 2 cm deep) stand out in the
  // deviation layer of this mesh: each one the flight covers (70 % of it and of
  // the ring around it, as the dense test counts) by 3 sigma of its local
  // background, the measure the issue gives for cracks. Measured 8.5 and 3.5
  // sigma (the second is 1 degree past an octagon corner, where the mesh is
  // noisier); the third brick lies at the top edge of the flight's coverage
  // (92 % of it in the mesh, 48 % of its ring). With the mesher's smoothing at
  // 5 cm they were 5.5 and 2.9.
  // Unwrapped on the true axis, on the grid of defects.json.
  io::Mesh in_truth = mesh;
  for (Eigen::Vector3f& v : in_truth.vertices)
    v = (truth_from_map * v.cast<double>()).cast<float>();
  pipeline::WallOrthoimageOptions wall;
  wall.mm_per_px = 4;
  wall.deep_zoom = false;
  wall.axis = io::testing::TrueAxis(sim::Chimney(sim::PresetParams("mockup"), {}).MeanRadius(2.0));
  pipeline::RenderWallOrthoimage(in_truth, dir / "wall", wall);
  int bricks = 0;
  for (const io::testing::DefectContrast& d :
       io::testing::DefectContrasts(dir / "wall", sim_flight.root + "/ground_truth/defects.json")) {
    std::printf(
        "  defect %d (%s, %.1f mm deep): %.0f %% covered (ring %.0f %%), %+.1f mm against sigma "
        "%.1f mm = %.1f sigma\n",
        d.id, d.type.c_str(), d.depth_mm, 100 * d.covered, 100 * d.ring_covered, d.signal_mm,
        d.sigma_mm, d.Sigmas());
    if (d.type == "missing_brick" && d.Measurable()) {
      EXPECT_GE(d.Sigmas(), 3.0) << "brick " << d.id;
      ++bricks;
    }
  }
  EXPECT_GE(bricks, 2);
}

}  // namespace
}  // namespace flue::recon
