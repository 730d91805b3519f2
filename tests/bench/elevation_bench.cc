// Speed of the down camera's mapping (issue 25). Goals, 2 cores here: a depth-filter update
// of one 752x480 frame <= 30 ms; an elevation-map update with one 752x480 depth map <= 2 ms.
// Input: a chimney floor (simulation/floor_scene.h, seed 1) seen from 2 m, rendered once
// (a reference and `--frames` updates drifting sideways 3 cm a frame); the filter's time is
// per update (its search shrinks as the seeds converge: the median and the maximum); the map
// update takes the renderer's true depth of a frame (every pixel, 361k depths), best of 20.
// Peers in the same run: OpenCV's StereoBM and StereoSGBM on a rectified 752x480 pair of the
// same floor (10 cm baseline, 64 disparities), and OpenCV rgbd's depthTo3d of the same depth
// map (the unprojection alone, no map). Published (Forster et al. 2015, a phone's CPU):
// depth-map update 150 ms, regularisation 133 ms, elevation update 10 ms.
//
//   build/tests/bench/flue_bench_elevation [--frames 15]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/rgbd.hpp>

#include "reconstruction/depth_filter.h"
#include "reconstruction/depth_regularization.h"
#include "reconstruction/elevation_map.h"
#include "simulation/floor_scene.h"
#include "simulation/floor_scene_renderer.h"
#include "simulation/floor_tags.h"
#include "simulation/rig.h"

namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

template <typename F>
double BestMs(int runs, F&& f) {
  double best = 1e30;
  for (int i = 0; i < runs; ++i) {
    const auto start = Clock::now();
    f();
    best = std::min(best, Ms(start));
  }
  return best;
}

Eigen::Isometry3d Pose(const flue::io::CameraCalibration& cam, int i) {
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
  world_from_body.linear() =
      Eigen::AngleAxisd(0.2 + 0.005 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  world_from_body.translation() = Eigen::Vector3d(-0.3 + 0.03 * i, -0.1 + 0.01 * i, 2.1);
  return world_from_body * cam.cam_from_body.inverse();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace flue;
  int frames = 15;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0) frames = std::max(1, std::atoi(argv[i + 1]));
  }
  const sim::FloorScene scene(sim::FloorSceneOptions{}, 1);
  const io::CameraCalibration cam =
      sim::DownCamera(sim::FloorTagOptions{}, 10, sim::SimulatedRig({}).back());
  sim::FloorRenderOptions render;
  render.supersample = 1;
  const sim::FloorSceneRenderer renderer(scene, cam.camera, render);
  std::printf("rendering %d frames of 752x480 ...\n", frames + 1);
  std::vector<cv::Mat> images;
  for (int i = 0; i <= frames; ++i) images.push_back(renderer.Render(Pose(cam, i), true, 7 + i));

  // The depth filter, frame by frame.
  recon::DepthFilter filter(cam.camera, recon::DepthFilterOptions{});
  auto start = Clock::now();
  filter.SetReference(images[0], Pose(cam, 0), 2.0);
  const double reference_ms = Ms(start);
  std::vector<double> update_ms;
  for (int i = 1; i <= frames; ++i) {
    start = Clock::now();
    filter.Update(images[static_cast<std::size_t>(i)], Pose(cam, i));
    update_ms.push_back(Ms(start));
  }
  recon::DepthMap map = recon::DepthMapFromSeeds(filter, false);
  const double regularization_ms = BestMs(5, [&] {
    recon::DepthMap copy = map;
    copy.depth = map.depth.clone();
    recon::RegularizeDepth(recon::RegularizationOptions{}, copy);
  });
  std::vector<double> sorted = update_ms;
  std::sort(sorted.begin(), sorted.end());
  const double median_ms = sorted[sorted.size() / 2], max_ms = sorted.back();

  // Peers: block matching on a rectified pair of the same size and floor.
  const io::Camera pinhole(752, 480, cam.camera.intrinsics());
  const sim::FloorSceneRenderer rectified(scene, pinhole, render);
  Eigen::Isometry3d right = Pose(cam, 0);
  right.translation() += right.linear() * Eigen::Vector3d(0.1, 0, 0);
  const cv::Mat left_image = rectified.Render(Pose(cam, 0), true, 1);
  const cv::Mat right_image = rectified.Render(right, true, 2);
  cv::Mat disparity;
  const auto bm = cv::StereoBM::create(64, 15);
  const double bm_ms = BestMs(5, [&] { bm->compute(left_image, right_image, disparity); });
  const auto sgbm = cv::StereoSGBM::create(0, 64, 5, 8 * 25, 32 * 25);
  const double sgbm_ms = BestMs(3, [&] { sgbm->compute(left_image, right_image, disparity); });

  // The elevation update with a whole depth map, and its peer.
  const cv::Mat depth = renderer.RenderDepth(Pose(cam, 0));
  const cv::Mat sigma2(depth.size(), CV_32F, cv::Scalar(1e-4));
  const cv::Mat rays = recon::RayTable(cam.camera);
  recon::ElevationMapOptions eo;
  eo.cells = 128;
  eo.resolution_m = 0.04;
  recon::ElevationMap elevation(eo, Pose(cam, 0).translation().head<2>());
  int fused = 0;
  const double elevation_ms =
      BestMs(20, [&] { fused = elevation.Update(depth, sigma2, rays, Pose(cam, 0)).fused; });
  const auto& in = cam.camera.intrinsics();
  const cv::Mat k = (cv::Mat_<float>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  cv::Mat points;
  const double depth_to_3d_ms = BestMs(20, [&] { cv::rgbd::depthTo3d(depth, k, points); });

  std::printf("depth filter, %zu seeds (one per 8 px block with gradient), %d updates:\n",
              filter.seeds().size(), frames);
  std::printf(
      "  reference %.2f ms; update median %.2f ms, max %.2f ms (goal <= 30 ms); "
      "%d seeds converged\n",
      reference_ms, median_ms, max_ms, filter.ConvergedCount());
  std::printf("  per update:");
  for (const double ms : update_ms) std::printf(" %.1f", ms);
  std::printf("\n  regularisation (Huber-L1, %d x %d blocks, 150 iterations): %.2f ms\n",
              map.depth.cols, map.depth.rows, regularization_ms);
  std::printf(
      "  peers, rectified 752x480 pair: StereoBM %.2f ms (filter median / BM = %.2f), "
      "StereoSGBM %.2f ms (median / SGBM = %.2f)\n",
      bm_ms, median_ms / bm_ms, sgbm_ms, median_ms / sgbm_ms);
  std::printf(
      "elevation update, one 752x480 depth map (%d of %d depths fused): %.3f ms "
      "(goal <= 2 ms); peer rgbd::depthTo3d %.3f ms (ratio %.2f)\n",
      fused, depth.rows * depth.cols, elevation_ms, depth_to_3d_ms, elevation_ms / depth_to_3d_ms);
  std::printf(
      "published (Forster 2015, phone CPU): depth-map update 150 ms, regularisation "
      "133 ms, elevation update 10 ms\n");
  return 0;
}
