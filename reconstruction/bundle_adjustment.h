#pragma once

// Global bundle adjustment of the stereo keyframes (Ceres): one pose per stereo
// pair, cam1 held at the calibrated cam1_from_cam0 (the baseline fixes the
// scale, so there is no scale drift), reprojection error of every track
// observation in both raw images through the cameras' distortion, Cauchy loss
// (an aliased match on repetitive masonry must lose its pull, not keep a linear
// one as under Huber).
// Pass "points" moves the points alone (their stereo starts are noisy), pass
// "poses and points" keeps the intrinsics fixed; pass "intrinsics" also
// refines each camera's focal lengths, principal point and distortion (tried
// on a share of the tracks first, see intrinsics_trial_fraction). Between
// passes, observations further than `outlier_px` are dropped. The first
// keyframe is held fixed (the gauge). Consecutive keyframes are also tied by the
// onboard estimate's relative motion, weakly (a few cm, a degree): over a
// fraction of a second it is good, and it carries the map across a stretch
// where vision finds nothing (a door, a textureless panel).

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/progress.h"
#include "io/stereo_rig.h"
#include "reconstruction/inertial_bundle.h"
#include "reconstruction/tracks.h"

namespace flue::recon {

struct BundleOptions {
  bool refine_intrinsics = true;  // run the second pass
  // ... and keep it only when it lowers the reprojection rms by this fraction:
  // a calibration that is already right gains nothing, and its refinement then
  // absorbs errors of the structure instead (docs/tuning.md).
  double min_intrinsics_gain = 0.02;
  // The intrinsics pass is tried first on this share of the tracks (every
  // 1/share-th; all of them when that is under 2,000) and runs on all only
  // when the trial gains as above: on the demo sample the full pass took 7.9 s
  // to be undone (docs/tuning.md). 1: no trial.
  double intrinsics_trial_fraction = 0.25;
  double loss_px = 1.0;               // Cauchy loss scale
  double outlier_px = 3.0;            // dropped after the first pass
  double prior_translation_m = 0.02;  // sigma of the onboard relative motion; 0: not used
  double prior_rotation_deg = 1.0;
  int max_iterations = 100;  // per pass
  int threads = 2;
  ProgressCallback progress;  // stage "bundle adjustment", per Ceres iteration
  std::string Check() const;
};

struct BundlePass {
  std::string name;
  double initial_rms_px = 0, final_rms_px = 0;  // over the observations of the pass
  int iterations = 0;
  double seconds = 0;
  std::string report;                              // Ceres' BriefReport
  std::vector<Eigen::Isometry3d> world_from_cam0;  // every keyframe after the pass
  bool accepted = true;  // false: undone (the intrinsics pass that gained too little)
};

struct BundleSummary {
  std::vector<BundlePass> passes;
  std::size_t points = 0, observations = 0, outliers = 0;
  bool intrinsics_refined = true;  // the intrinsics pass ran and was kept
  // Reprojection RMS of the map's inlier observations (the passes' RMS before
  // the outliers go include them).
  double inlier_rms_px = 0;
  // With the IMU: its factors, the refined gravity tilt and the biases.
  std::size_t imu_factors = 0;
  double gravity_tilt_deg = 0;  // how far the refined gravity turned from the tracked world's z
  Eigen::Vector3d first_gyro_bias_rad_s = Eigen::Vector3d::Zero(),
                  first_accel_bias_m_s2 = Eigen::Vector3d::Zero();
};

// Refines `keyframes[k].world_from_cam0` and `rig`'s cameras in place and
// returns the tracks' points (world) in `points`, one per track. Throws
// flue::InputError for fewer than two keyframes or no tracks, flue::Cancelled.
// With `imu` (one time and velocity per keyframe), the poses-and-points passes
// also carry the IMU factors (inertial_bundle.h) instead of the relative-motion
// prior, and the result is turned into the refined gravity's frame (z up).
BundleSummary AdjustBundle(std::vector<Keyframe>& keyframes, const TrackSet& tracks,
                           io::StereoRig& rig, std::vector<Eigen::Vector3d>& points,
                           const BundleOptions& options, const BundleImu* imu = nullptr);

}  // namespace flue::recon
