#pragma once

// Feature tracks across stereo keyframes. Pairs of keyframes are matched where
// the pose prior says they look at the same wall: each keyframe with its next
// few, and, for loop closure, keyframes far apart in time whose views overlap
// (the spiral's neighbouring turns). Each stereo point of keyframe a is
// predicted in b's cam0 by the prior, found there by pyramidal Lucas-Kanade
// started at the prediction (descriptors alone mismatch on grainy, repetitive
// masonry), kept when the flow runs back to where it started, and the pair is
// verified by PnP RANSAC of a's stereo points against the found pixels. On
// request the inliers are also found in b's cam1 (flow started where the
// verified motion puts them), so b observes each point in stereo too. A track
// is one keyframe's stereo point with every observation found of it.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "io/progress.h"
#include "io/stereo_rig.h"
#include "reconstruction/stereo_features.h"

namespace flue::recon {

struct Keyframe {
  std::size_t pair = 0;   // index into Dataset::stereo_pairs
  std::int64_t t_ns = 0;  // cam0 exposure, camera clock
  Eigen::Isometry3d prior_world_from_cam0 = Eigen::Isometry3d::Identity();  // onboard estimate
  Eigen::Isometry3d world_from_cam0 = Eigen::Isometry3d::Identity();        // prior, then refined
  StereoFeatures features;
};

struct TrackOptions {
  int neighbours = 4;                // each keyframe is matched with its next this many
  double search_radius = 0.05;       // LK result within this of the prediction (x width)
  double loop_search_radius = 0.12;  // the same for loop closures (prior drift over a turn)
  double loop_max_distance_m = 1.5;  // loop candidates: camera centres at most this far apart
  double loop_max_angle_deg = 45;    // ... and optical axes at most this far apart
  int loops_per_keyframe = 3;        // the nearest candidates only (each costs a flow and a PnP)
  int window_px = 15;                // Lucas-Kanade window (docs/tuning.md)
  int pyramid_levels = 3;
  double max_back_error_px = 0.5;    // forward-backward flow check
  double inlier_px = 2.0;            // PnP RANSAC: reprojection error of an inlier
  int min_inliers = 15;              // fewer: the two keyframes are not linked
  double min_inlier_fraction = 0.6;  // of the flow candidates; below: aliasing, not a match
  int loop_min_inliers = 30;         // loop closures must be sure: a wrong one bends the map
  int ransac_iterations = 200;
  // Also observe in b's cam1. Off: the cam0-to-cam1 flow is noisier, and on
  // one of two simulated chimneys it made the trajectory worse (docs/tuning.md).
  bool cam1_observations = false;
  double cam1_max_px = 2.0;   // cam1 flow within this of the verified prediction
  ProgressCallback progress;  // stage "matching"
  std::string Check() const;
};

struct KeyframeLink {
  int a = 0, b = 0;    // keyframe indices, a < b
  int candidates = 0;  // descriptor matches near the prediction
  int inliers = 0;
  bool loop = false;
  // RANSAC's motion: cam0 of b from cam0 of a.
  Eigen::Isometry3d b_from_a = Eigen::Isometry3d::Identity();
};

struct Observation {
  int keyframe = 0;
  int camera = 0;         // 0 or 1
  Eigen::Vector2d pixel;  // raw
};

struct Track {
  int keyframe = 0, feature = 0;          // the stereo point it starts from
  std::vector<Observation> observations;  // its own two, then those found elsewhere
};

struct TrackSet {
  std::vector<Track> tracks;        // each seen by >= 2 keyframes
  std::vector<KeyframeLink> links;  // verified pairs only
  std::size_t attempted_pairs = 0, loop_pairs = 0;
};

// Keyframe k's raw image of `camera` (0, 1), 8-bit grey; called in keyframe
// order, with look-backs for loop closures.
using GreyImageSource = std::function<cv::Mat(int keyframe, int camera)>;

struct PairResult {
  std::vector<std::pair<int, Eigen::Vector2d>> found;  // feature of a, pixel in b; empty: no match
  int candidates = 0;                                  // flow results near their prediction
  Eigen::Isometry3d b_from_a = Eigen::Isometry3d::Identity();  // PnP's motion, cam0 to cam0
};

// One match as above: a's stereo points predicted into image_b (cam0) by
// prior_b_from_a, followed there by Lucas-Kanade within radius_px, verified by
// PnP RANSAC (at least min_inliers, and o.min_inlier_fraction of the candidates).
PairResult MatchIntoImage(const Keyframe& a, const Eigen::Isometry3d& prior_b_from_a,
                          const cv::Mat& image_a, const cv::Mat& image_b, const io::Camera& cam0,
                          double radius_px, int min_inliers, const TrackOptions& o);

// Throws flue::InputError for invalid options, flue::Cancelled.
TrackSet BuildTracks(const std::vector<Keyframe>& keyframes, const io::StereoRig& rig,
                     const GreyImageSource& images, const TrackOptions& options);

}  // namespace flue::recon
