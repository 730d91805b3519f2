// The depth filter on rendered frames of the down camera over the industrial chimney's
// tagged floor (simulation/floor_tags.h: a flat floor at z = 0 with self-lit tag
// panels), against the true depth: the reference ray's intersection with the floor.
// Metric: relative depth error |z - z_true| / z_true of converged seeds.

#include "reconstruction/depth_filter.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "io/error.h"
#include "reconstruction/depth_regularization.h"
#include "simulation/chimney_defects.h"
#include "simulation/chimney_presets.h"
#include "simulation/floor_scene.h"
#include "simulation/floor_scene_renderer.h"
#include "simulation/floor_tags.h"
#include "simulation/rig.h"

namespace flue::recon {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct FloorScene {
  sim::ChimneyParams params = sim::PresetParams("industrial");
  sim::Chimney chimney{params, sim::GenerateDefects(params, 0, 1)};
  sim::FloorTagOptions options;
  io::CameraCalibration cam;
  std::unique_ptr<sim::FloorRenderer> renderer;

  FloorScene() {
    options.supersample = 2;  // fast; the floor's 2 cm texture spans 4 px at 2 m
    cam = sim::DownCamera(options, 10, sim::SimulatedRig({}).back());
    renderer = std::make_unique<sim::FloorRenderer>(chimney, sim::LayFloorTags(chimney, options, 3),
                                                    cam.camera, options.supersample);
  }
  // A slow sideways drift at `height_m` with a little descent and yaw.
  Eigen::Isometry3d WorldFromCam(int i, double height_m) const {
    Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
    world_from_body.linear() =
        Eigen::AngleAxisd(0.3 + 0.01 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    world_from_body.translation() =
        Eigen::Vector3d(-0.2 + 0.03 * i, 0.1 + 0.012 * i, height_m + 0.1 - 0.005 * i);
    return world_from_body * cam.cam_from_body.inverse();
  }
  // Depth z of a reference pixel on the floor plane z = 0.
  double TrueDepth(const Eigen::Isometry3d& world_from_cam, const Eigen::Vector3d& ray) const {
    const Eigen::Vector3d d = world_from_cam.linear() * ray;
    return -world_from_cam.translation().z() / d.z();
  }
};

struct FilterRun {
  int seeds = 0, converged = 0;
  double median_rel = NAN, p90_rel = NAN, regularized_median_rel = NAN;
  int regularized = 0;
};

FilterRun RunFilter(const FloorScene& scene, double height_m, int frames, bool noise) {
  DepthFilter filter(scene.cam.camera, DepthFilterOptions{});
  const Eigen::Isometry3d ref = scene.WorldFromCam(0, height_m);
  filter.SetReference(scene.renderer->Render(ref, noise, 1), ref, 2.5);
  for (int i = 1; i <= frames; ++i) {
    const Eigen::Isometry3d pose = scene.WorldFromCam(i, height_m);
    const DepthUpdateSummary s = filter.Update(scene.renderer->Render(pose, noise, 1 + i), pose);
    std::cout << "frame " << i << ": " << s.seeds << " seeds, " << s.matched << " matched, "
              << s.converged << " converged, " << s.dropped << " dropped, " << s.seconds * 1e3
              << " ms\n";
  }
  FilterRun run;
  run.seeds = static_cast<int>(filter.seeds().size());
  std::vector<double> rel;
  for (const DepthSeed& s : filter.seeds()) {
    if (!s.converged || s.dropped) continue;
    const double truth = scene.TrueDepth(ref, s.ray);
    rel.push_back(std::abs(s.mu - truth) / truth);
  }
  run.converged = static_cast<int>(rel.size());
  run.median_rel = Median(rel);
  if (!rel.empty()) {
    std::sort(rel.begin(), rel.end());
    run.p90_rel = rel[rel.size() * 9 / 10];
  }
  DepthMap map = DepthMapFromSeeds(filter, false);
  RegularizeDepth(RegularizationOptions{}, map);
  std::vector<double> reg;
  for (int y = 0; y < map.depth.rows; ++y) {
    for (int x = 0; x < map.depth.cols; ++x) {
      const float z = map.depth.at<float>(y, x);
      if (!std::isfinite(z)) continue;
      const Eigen::Vector3d ray = scene.cam.camera.Unproject(
          Eigen::Vector2d(map.pixel_x.at<float>(y, x), map.pixel_y.at<float>(y, x)));
      const double truth = scene.TrueDepth(ref, ray);
      reg.push_back(std::abs(z - truth) / truth);
    }
  }
  run.regularized = static_cast<int>(reg.size());
  run.regularized_median_rel = Median(reg);
  std::cout << (noise ? "noisy" : "noise-free") << " at " << height_m << " m, " << frames
            << " frames: " << run.converged << " of " << run.seeds
            << " seeds converged, depth error median " << 100 * run.median_rel << " %, p90 "
            << 100 * run.p90_rel << " %; regularised " << run.regularized << " blocks, median "
            << 100 * run.regularized_median_rel << " %\n";
  return run;
}

TEST(DepthFilter, ConvergedDepthsOnTheTaggedFloorAt2m) {
  const FloorScene scene;
  const FilterRun run = RunFilter(scene, 2.0, 15, true);
  EXPECT_GT(run.converged, run.seeds / 3);
  EXPECT_LE(run.median_rel, 0.01);
  EXPECT_LE(run.p90_rel, 0.03);
  EXPECT_GE(run.regularized, run.converged);
  EXPECT_LE(run.regularized_median_rel, 0.01);
}

// The landing floors (simulation/floor_scene.h): rubble, bricks, boxes; truth from the
// renderer's depth image at the seed's pixel (bilinear would blur edges: the nearest pixel).
double FloorSceneDepthError(const sim::FloorSceneOptions& scene_options, std::uint64_t seed) {
  const sim::FloorScene scene(scene_options, seed);
  const io::CameraCalibration cam =
      sim::DownCamera(sim::FloorTagOptions{}, 10, sim::SimulatedRig({}).back());
  sim::FloorRenderOptions render;
  render.supersample = 1;
  const sim::FloorSceneRenderer renderer(scene, cam.camera, render);
  const auto pose = [&](int i) {
    Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
    world_from_body.linear() =
        Eigen::AngleAxisd(0.2 + 0.005 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    world_from_body.translation() =
        Eigen::Vector3d(-0.3 + 0.03 * i, -0.1 + 0.01 * i, scene_options.floor_z_m + 2.1);
    return Eigen::Isometry3d(world_from_body * cam.cam_from_body.inverse());
  };
  DepthFilter filter(cam.camera, DepthFilterOptions{});
  filter.SetReference(renderer.Render(pose(0), true, seed * 100), pose(0), 2.0);
  for (int i = 1; i <= 15; ++i)
    filter.Update(renderer.Render(pose(i), true, seed * 100 + i), pose(i));
  const cv::Mat truth = renderer.RenderDepth(pose(0));
  std::vector<double> rel;
  for (const DepthSeed& s : filter.seeds()) {
    if (!s.converged || s.dropped) continue;
    const float z = truth.at<float>(static_cast<int>(std::lround(s.pixel.y())),
                                    static_cast<int>(std::lround(s.pixel.x())));
    if (std::isfinite(z)) rel.push_back(std::abs(s.mu - z) / z);
  }
  std::sort(rel.begin(), rel.end());
  const double median = Median(rel);
  std::cout << sim::FloorKindName(scene_options.kind) << " seed " << seed
            << (scene_options.textureless ? " textureless" : "") << " light " << scene_options.light
            << ": " << rel.size() << " of " << filter.seeds().size()
            << " seeds converged, depth error median " << 100 * median << " %, p90 "
            << (rel.empty() ? NAN : 100 * rel[rel.size() * 9 / 10]) << " %\n";
  EXPECT_GT(rel.size(), filter.seeds().size() / 4);
  return median;
}

TEST(DepthFilter, ConvergedDepthsOnTheLandingFloorsAt2m) {
  sim::FloorSceneOptions o;
  o.kind = sim::FloorKind::kChimney;
  EXPECT_LE(FloorSceneDepthError(o, 1), 0.01);
  o.kind = sim::FloorKind::kYard;
  EXPECT_LE(FloorSceneDepthError(o, 2), 0.01);
}

// Vogiatzis-Hernandez: a seed fed a true depth among uniform outliers settles on it,
// its inlier probability near the true ratio.
TEST(DepthFilter, FusionFindsTheInlierDepthAmongOutliers) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.02);
  std::uniform_real_distribution<double> outlier(0.5, 5.0);
  std::bernoulli_distribution inlier(0.7);
  DepthSeed s;
  s.mu = 2.75;
  s.sigma2 = 4.5 * 4.5 / 36;
  for (int i = 0; i < 200; ++i) {
    FuseDepthMeasurement(inlier(rng) ? 2.0 + noise(rng) : outlier(rng), 0.02 * 0.02, 4.5, s);
  }
  EXPECT_NEAR(s.mu, 2.0, 0.01);
  EXPECT_LT(std::sqrt(s.sigma2), 0.005);
  EXPECT_NEAR(s.InlierProbability(), 0.7, 0.1);
}

// tau: moving the point by tau along the reference ray turns the ray from the other
// camera by one pixel's angle.
TEST(DepthFilter, OnePixelErrorTurnsTheOtherRayByOnePixel) {
  const Eigen::Vector3d ray(0.2, -0.1, 1.0);
  const Eigen::Vector3d centre(0.3, 0.05, 0.02);
  const double z = 2.0, angle = 1.0 / 450;
  const double tau = OnePixelDepthError(ray, z, centre, angle);
  const Eigen::Vector3d a = ray * z - centre, b = ray * (z + tau) - centre;
  EXPECT_NEAR(std::acos(a.normalized().dot(b.normalized())), angle, 1e-6);
  // The stereo rule of thumb: tau ~ z^2 / (f b) for a sideways baseline.
  EXPECT_NEAR(tau, z * z * angle / centre.norm(), 0.3 * tau);
}

TEST(DepthFilter, BadOptionsAndImagesAreRefused) {
  DepthFilterOptions o;
  o.max_depth_m = o.min_depth_m;
  EXPECT_FALSE(o.Check().empty());
  const io::Camera camera(64, 48, {50, 50, 32, 24});
  EXPECT_THROW(DepthFilter(camera, o), flue::InputError);
  DepthFilter filter(camera, DepthFilterOptions{});
  EXPECT_THROW(filter.SetReference(cv::Mat(10, 10, CV_8UC1), Eigen::Isometry3d::Identity(), 1),
               flue::InputError);
  RegularizationOptions r;
  r.iterations = 0;
  DepthMap map;
  EXPECT_THROW(RegularizeDepth(r, map), flue::InputError);
}

}  // namespace
}  // namespace flue::recon
