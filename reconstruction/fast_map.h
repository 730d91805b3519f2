#pragma once

// The map of the fast on-site reconstruction: keyframes chosen by the motion of
// the onboard pose prior, stereo map points per keyframe, tracks across
// keyframes (neighbours and loop closures), and global bundle adjustment.

#include <string>
#include <vector>

#include "io/dataset.h"
#include "io/progress.h"
#include "reconstruction/bundle_adjustment.h"
#include "reconstruction/stereo_features.h"
#include "reconstruction/tracks.h"

namespace flue::recon {

struct FastMapOptions {
  double keyframe_translation_m = 0.3;  // a new keyframe after this much motion ...
  double keyframe_rotation_deg = 8;     // ... or this much turning
  StereoFeatureOptions features;
  TrackOptions tracks;
  BundleOptions bundle;
  ProgressCallback progress;  // stages "keyframes", "matching", "bundle adjustment"
  std::string Check() const;
};

struct FastMapSummary {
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

// Throws flue::InputError naming frames when the flight has no rig, no poses,
// fewer than two usable keyframes or no keyframes that overlap; flue::Cancelled.
FastMap BuildFastMap(const io::Dataset& flight, const FastMapOptions& options);

}  // namespace flue::recon
