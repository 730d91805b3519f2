#pragma once

// Tracking a flight without a pose file: stereo + IMU visual odometry, the prior
// the fast map is then built on. Per stereo pair, in time order:
//   1. predict cam0's pose from the last tracked pair: the rotation from the
//      preintegrated gyroscope (real flights turn at up to 166 deg/s, 17 deg
//      between frames at 10 Hz: no motion model predicts that), the position at
//      the last tracked velocity (constant velocity; without the IMU the rotation
//      is extrapolated the same way);
//   2. follow the current keyframe's stereo points into the pair's cam0 by
//      pyramidal Lucas-Kanade started at the predicted pixels, kept when the flow
//      runs back to where it started and ends near the prediction;
//   3. PnP RANSAC of the keyframe's stereo points against the found pixels, the
//      prediction as the start, gives the pose;
//   4. a new keyframe (its stereo points extracted) when the pose has moved or
//      turned past the keyframe thresholds from the current one, or when the
//      keyframe's points run out (fewer than `renew_inliers` tracked).
// A pair not found near its prediction is searched again in a wider radius
// (the first pairs have no motion to predict from). One that cannot be tracked
// keeps the prediction (named in `lost`) and
// starts a new keyframe. The world frame: z up from the accelerometer's mean
// over the first `gravity_window_s` (the vehicle hovers still at take-off), the
// origin and yaw at the first pair's body; without the IMU, the first body frame.
// Scale comes from the stereo baseline.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/dataset.h"
#include "io/progress.h"
#include "reconstruction/stereo_features.h"
#include "reconstruction/tracks.h"

namespace flue::recon {

struct StereoInertialOptions {
  bool use_imu = true;                  // false: stereo alone, constant-velocity prediction
  double keyframe_translation_m = 0.3;  // as FastMapOptions
  double keyframe_rotation_deg = 8;
  int renew_inliers = 60;  // a new keyframe when fewer of its points are tracked
  StereoFeatureOptions features;
  // Lucas-Kanade window, pyramid, forward-backward check, PnP RANSAC inlier
  // threshold, min_inliers and min_inlier_fraction, as between keyframes.
  TrackOptions flow;
  double search_radius = 0.08;       // flow within this of the prediction (x image width)
  double wide_search_radius = 0.25;  // ... retried with this when nothing was found
  // PnP's pose further than this from its start is taken for aliasing, not motion.
  double max_jump_m = 0.25;
  double max_jump_deg = 15;
  double gravity_window_s = 0.5;  // accelerometer mean for the initial gravity direction
  ProgressCallback progress;      // stage "tracking"
  std::string Check() const;
};

struct StereoInertialSummary {
  std::string prior;  // "imu+stereo tracking" or "stereo tracking (no IMU)"
  std::size_t pairs = 0, tracked = 0;
  std::vector<std::string> lost;     // pairs whose pose is the prediction alone (frames named)
  std::vector<std::string> skipped;  // keyframe candidates with too few stereo points
  double mean_inliers = 0;           // PnP inliers per tracked pair
  double seconds = 0;
};

struct StereoInertialTrack {
  std::vector<Keyframe> keyframes;  // prior and world_from_cam0: the tracked pose; features
  // world_from_body per stereo pair (cam0's exposure); nullopt before the first keyframe.
  std::vector<std::optional<Eigen::Isometry3d>> world_from_body;
  std::vector<std::int64_t> t_ns;          // cam0 exposure per pair, camera clock
  std::vector<io::ImuSample> imu_in_body;  // the IMU's samples turned into the body frame
  StereoInertialSummary summary;
};

// Throws flue::InputError for invalid options, a flight without a rig, or
// (use_imu) without an IMU or whose IMU does not cover the frames; flue::Cancelled.
StereoInertialTrack TrackStereoInertial(const io::Dataset& flight,
                                        const io::StereoRectification& rectification,
                                        const StereoInertialOptions& options);

// The image Lucas-Kanade follows: grey, high-passed (the LED's fall-off and the
// vignetting stay put in the image while the wall moves: follow the wall, not
// the light).
cv::Mat TrackingImage(const cv::Mat& bgr);

}  // namespace flue::recon
