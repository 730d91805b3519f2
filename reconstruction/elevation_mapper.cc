#include "reconstruction/elevation_mapper.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "io/error.h"

namespace flue::recon {

namespace {

double Since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

ElevationMapperOptions Checked(const ElevationMapperOptions& options) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  return options;
}

}  // namespace

std::string ElevationMapperOptions::Check() const {
  if (std::string e = filter.Check(); !e.empty()) return e;
  if (std::string e = regularization.Check(); !e.empty()) return e;
  if (std::string e = map.Check(); !e.empty()) return e;
  if (octree) {
    if (std::string e = octree_options.Check(); !e.empty()) return e;
  }
  if (map.block_px != filter.block_px)
    return "the map's resolution block must be the depth filter's block";
  if (max_frames < 1) return "a reference frame needs at least one update";
  if (!(converged_share > 0 && converged_share <= 1)) return "converged share must be in (0, 1]";
  if (!(min_matched_share >= 0 && min_matched_share < 1))
    return "minimum matched share must be in [0, 1)";
  if (!(initial_depth_m > 0)) return "initial depth must be positive";
  return {};
}

ElevationMapper::ElevationMapper(const io::Camera& camera, const ElevationMapperOptions& options)
    : camera_(camera),
      options_(Checked(options)),
      filter_(camera, options.filter),
      map_(options.map, Eigen::Vector2d::Zero()) {
  if (options.octree) octree_.emplace(options.octree_options, Eigen::Vector3d::Zero());
}

double ElevationMapper::DepthGuess(const Eigen::Isometry3d& world_from_cam) const {
  if (!has_ground_) return options_.initial_depth_m;
  return std::max(world_from_cam.translation().z() - ground_z_, options_.filter.min_depth_m);
}

ElevationFrameTiming ElevationMapper::AddFrame(std::int64_t t_ns, const cv::Mat& image,
                                               const Eigen::Isometry3d& world_from_cam) {
  const auto start = std::chrono::steady_clock::now();
  ElevationFrameTiming timing;
  timing.t_ns = t_ns;
  if (has_reference_) {
    timing.filter = filter_.Update(image, world_from_cam);
    if (timing.filter.used) ++frames_on_reference_;
    const int live = filter_.LiveCount();
    const int open = live - filter_.ConvergedCount();
    const bool done = frames_on_reference_ >= options_.max_frames ||
                      filter_.ConvergedCount() >= options_.converged_share * live;
    const bool lost =
        timing.filter.used && open > 0 && timing.filter.matched < options_.min_matched_share * open;
    if (done || lost) {
      const ElevationFrameTiming fused = FuseReference();
      timing.fused = fused.fused;
      timing.fused_blocks = fused.fused_blocks;
      timing.regularization_s = fused.regularization_s;
      timing.elevation_s = fused.elevation_s;
      timing.octree_s = fused.octree_s;
      has_reference_ = false;
    }
  }
  if (!has_reference_) {
    filter_.SetReference(image, world_from_cam, DepthGuess(world_from_cam));
    has_reference_ = true;
    frames_on_reference_ = 0;
    ++references_;
    timing.reference = true;
  }
  timing.resolution_m = map_.resolution_m();
  timing.total_s = Since(start);
  return timing;
}

ElevationFrameTiming ElevationMapper::Finish() {
  ElevationFrameTiming timing;
  if (has_reference_) timing = FuseReference();
  has_reference_ = false;
  timing.resolution_m = map_.resolution_m();
  return timing;
}

ElevationFrameTiming ElevationMapper::FuseReference() {
  ElevationFrameTiming timing;
  DepthMap depth = DepthMapFromSeeds(filter_, !options_.regularize);
  if (options_.regularize) {
    timing.regularization_s = RegularizeDepth(options_.regularization, depth).seconds;
  }
  std::vector<float> depths;
  for (int y = 0; y < depth.depth.rows; ++y) {
    for (int x = 0; x < depth.depth.cols; ++x) {
      if (std::isfinite(depth.depth.at<float>(y, x))) depths.push_back(depth.depth.at<float>(y, x));
    }
  }
  if (depths.empty()) return timing;
  std::nth_element(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2),
                   depths.end());
  const double median = depths[depths.size() / 2];
  const Eigen::Isometry3d& world_from_ref = filter_.world_from_reference();
  // The down camera's optical axis is near the vertical: the median depth is its height.
  ground_z_ = world_from_ref.translation().z() - median;
  has_ground_ = true;
  const auto start = std::chrono::steady_clock::now();
  map_.Move(world_from_ref.translation().head<2>());
  map_.AdaptResolution(median, camera_.intrinsics().fx);
  const ElevationUpdateSummary s = map_.UpdateBlocks(depth.depth, depth.sigma2, depth.pixel_x,
                                                     depth.pixel_y, camera_, world_from_ref);
  timing.elevation_s = Since(start);
  if (octree_) {
    const auto octree_start = std::chrono::steady_clock::now();
    const Eigen::Vector3d centre = world_from_ref.translation();
    for (int y = 0; y < depth.depth.rows; ++y) {
      for (int x = 0; x < depth.depth.cols; ++x) {
        const float z = depth.depth.at<float>(y, x);
        if (!(z > 0)) continue;
        const Eigen::Vector3d ray = camera_.Unproject(
            Eigen::Vector2d(depth.pixel_x.at<float>(y, x), depth.pixel_y.at<float>(y, x)));
        octree_->InsertRay(centre, world_from_ref * (z * ray), options_.carve);
      }
    }
    timing.octree_s = Since(octree_start);
  }
  timing.fused = true;
  timing.fused_blocks = s.fused;
  return timing;
}

}  // namespace flue::recon
