#pragma once

// The down camera's view of a FloorScene (simulation/floor_scene.h): rays through the real
// lens meet the scene's height field (rasterised once at raster_m, bilinear between samples,
// found by marching with steps bounded by a coarse max map, then bisection), lit by the
// vehicle's LED beside the lens (Lambert, falling off with distance squared) and the ambient
// light, both scaled by the scene's `light`; then the sensor's exposure and noise
// (simulation/renderer.h's ImageFormation). The ash hopper shows its dark bottom
// kHoleDepthM below the floor. Deterministic for a given noise key.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "io/camera.h"
#include "simulation/floor_scene.h"

namespace flue::sim {

struct FloorRenderOptions {
  double raster_m = 0.005;  // height-field samples for the ray march; (0.0005, 0.05] m
  int supersample = 2;      // rays per pixel along each axis, [1, 8]

  std::string Check() const;  // empty when usable
};

struct FloorHit {
  Eigen::Vector3d point_in_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double range_m = 0;
  float albedo = 0;
};

class FloorSceneRenderer {
 public:
  // Keeps a reference to `scene`, which must outlive the renderer. InputError for bad options.
  FloorSceneRenderer(const FloorScene& scene, const io::Camera& camera,
                     const FloorRenderOptions& options);

  // First intersection of the ray origin + t dir (t > 0) with the rendered surface; nullopt
  // when it leaves the scene's square without one. `dir` need not be unit.
  std::optional<FloorHit> Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
  // The 8-bit grey image at world_from_cam; sensor noise from `noise_key` when `noise`.
  cv::Mat Render(const Eigen::Isometry3d& world_from_cam, bool noise,
                 std::uint64_t noise_key) const;
  // Ground-truth depth (camera z, metres; NaN where a pixel's centre ray misses), CV_32FC1.
  cv::Mat RenderDepth(const Eigen::Isometry3d& world_from_cam) const;

  // The rendered height field at (x, y), bilinear; the hopper at its bottom.
  double RasterHeight(double x, double y) const;

 private:
  double CoarseMax(double x, double y) const;

  const FloorScene& scene_;
  io::Camera camera_;
  FloorRenderOptions options_;
  int n_ = 0;                  // raster samples per side
  double origin_ = 0;          // the square's minimum x and y
  std::vector<float> height_;  // n_ x n_, sample (i, j) at origin_ + (i, j) * raster_m
  std::vector<FloorMaterial> material_;
  int block_ = 8, nb_ = 0;     // coarse max map: blocks of block_ samples, dilated by one block
  std::vector<float> block_max_;
  std::vector<Eigen::Vector3f> corner_rays_;  // z = 1 rays at pixel corners, (w+1) x (h+1)
};

}  // namespace flue::sim
