#pragma once

// The map of the fast on-site reconstruction: keyframes chosen by the motion of
// the pose prior, stereo map points per keyframe, tracks across keyframes
// (neighbours and loop closures), and global bundle adjustment. The prior is
// the flight's pose file when it has one; without one, the flight is tracked by
// stereo + IMU (stereo_inertial_tracking.h), and the bundle adjustment then
// carries IMU factors between consecutive keyframes (inertial_bundle.h).

#include <optional>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "io/progress.h"
#include "reconstruction/bundle_adjustment.h"
#include "reconstruction/stereo_features.h"
#include "reconstruction/stereo_inertial_tracking.h"
#include "reconstruction/tracks.h"

namespace flue::recon {

struct FastMapOptions {
  double keyframe_translation_m = 0.3;  // a new keyframe after this much motion ...
  double keyframe_rotation_deg = 8;     // ... or this much turning
  StereoFeatureOptions features;
  TrackOptions tracks;
  BundleOptions bundle;
  // Without a pose file: use the IMU (false: stereo alone, constant-velocity
  // prediction, no IMU factors). Ignored when the flight has poses.
  bool use_imu = true;
  // Without a pose file: the tracking's own settings (its keyframe spacing,
  // stereo features and flow settings are taken from the fields above).
  StereoInertialOptions tracking;
  ProgressCallback progress;  // stages "keyframes" or "tracking", "matching", "bundle adjustment"
  std::string Check() const;
};

struct FastMapSummary {
  // "poses file <path>", "imu+stereo tracking" or "stereo tracking (no IMU)".
  std::string prior;
  std::optional<StereoInertialSummary> tracking;  // without a pose file
  std::size_t pairs = 0, keyframes = 0, map_points = 0;
  std::vector<std::string> skipped;  // keyframes left out, and why (frames named)
  TrackSet tracks;                   // links and counts (tracks themselves in FastMap)
  BundleSummary bundle;
  double seconds_features = 0, seconds_matching = 0, seconds_bundle = 0;
};

struct FastMap {
  std::vector<Keyframe> keyframes;      // refined world_from_cam0
  std::vector<Eigen::Vector3d> points;  // one per track, world
  std::vector<Track> tracks;
  io::StereoRig rig;  // refined intrinsics
  FastMapSummary summary;
};

// Throws flue::InputError naming frames when the flight has no rig, neither
// poses nor an IMU (unless use_imu is false), fewer than two usable keyframes or
// no keyframes that overlap; flue::Cancelled.
FastMap BuildFastMap(const io::Dataset& flight, const FastMapOptions& options);

}  // namespace flue::recon
