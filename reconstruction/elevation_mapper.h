#pragma once

// Forster et al. 2015's mapping loop, frame by frame as the vehicle runs it: the depth
// filter (reconstruction/depth_filter.h) on a reference frame, updated by every later
// frame; when the reference has had max_frames updates, or converged_share of its seeds
// converged, or a frame sees too little of it, its depth map is regularised
// (reconstruction/depth_regularization.h) and fused into the robot-centric elevation map
// (reconstruction/elevation_map.h), after the map moved under the reference camera and
// adapted its resolution to the height; the frame then becomes the next reference.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "io/camera.h"
#include "reconstruction/depth_filter.h"
#include "reconstruction/depth_regularization.h"
#include "reconstruction/elevation_map.h"
#include "reconstruction/occupancy_octree.h"

namespace flue::recon {

struct ElevationMapperOptions {
  DepthFilterOptions filter;
  RegularizationOptions regularization;
  ElevationMapOptions map;
  bool regularize = true;          // false: fuse the converged seeds as they are
  int max_frames = 20;             // updates per reference frame, >= 1
  double converged_share = 0.8;    // of the live seeds: switch the reference early, (0, 1]
  double min_matched_share = 0.2;  // a frame matching fewer of the live seeds ends it, [0, 1)
  double initial_depth_m = 2.0;    // the first reference's depth guess (later: the map's)
  // The 2024 method's map beside it: the same depth maps' points into a log-odds octree
  // (reconstruction/occupancy_octree.h), carving each point's ray from the camera.
  bool octree = false;
  OccupancyOctreeOptions octree_options;
  bool carve = true;

  std::string Check() const;  // empty when usable
};

struct ElevationFrameTiming {
  std::int64_t t_ns = 0;
  bool reference = false;     // this frame became a reference
  DepthUpdateSummary filter;  // the update by this frame (not run for the first)
  bool fused = false;         // a reference's depth map went into the map here
  int fused_blocks = 0;
  double regularization_s = 0;
  double elevation_s = 0;
  double octree_s = 0;      // the octree's inserts (with octree)
  double resolution_m = 0;  // the map's after this frame
  double total_s = 0;
};

class ElevationMapper {
 public:
  // Throws flue::InputError when options.Check() fails.
  ElevationMapper(const io::Camera& camera, const ElevationMapperOptions& options);

  // One 8-bit grey frame of the down camera at world_from_cam.
  ElevationFrameTiming AddFrame(std::int64_t t_ns, const cv::Mat& image,
                                const Eigen::Isometry3d& world_from_cam);
  // Fuses the current reference's depth map (the flight's end).
  ElevationFrameTiming Finish();

  const ElevationMap& map() const { return map_; }
  // With options.octree; nullptr otherwise.
  const OccupancyOctree* octree() const { return octree_ ? &*octree_ : nullptr; }
  int references() const { return references_; }

 private:
  ElevationFrameTiming FuseReference();
  double DepthGuess(const Eigen::Isometry3d& world_from_cam) const;

  io::Camera camera_;
  ElevationMapperOptions options_;
  DepthFilter filter_;
  ElevationMap map_;
  std::optional<OccupancyOctree> octree_;
  bool has_reference_ = false;
  int frames_on_reference_ = 0;
  int references_ = 0;
  bool has_ground_ = false;
  double ground_z_ = 0;  // the last reference's camera height minus its median depth
};

}  // namespace flue::recon
