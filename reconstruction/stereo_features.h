#pragma once

// Map points of one stereo keyframe: ORB features in rectified cam0, each found
// in rectified cam1 by normalised cross-correlation along its epipolar line
// (sub-pixel, with a uniqueness test: ORB descriptors alone mismatch on
// repetitive masonry) and triangulated from the calibrated baseline. Pixels are
// reported in the raw (distorted) images, so bundle adjustment can refine the
// distortion that produced them. `rectification` must have its remap tables.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "io/stereo_rig.h"

namespace flue::recon {

struct StereoFeatureOptions {
  int max_features = 3000;          // ORB keypoints per image
  double fast_threshold = 10;       // ORB's FAST threshold (grey levels); lower for dull walls
  double min_depth_m = 0.3, max_depth_m = 8.0;
  int patch_px = 11;                // correlation window (odd)
  double min_correlation = 0.8;     // normalised cross-correlation of a match
  double uniqueness = 0.05;         // the best peak beats any other (2 px away) by this
  std::string Check() const;
};

struct StereoFeatures {
  std::vector<Eigen::Vector2d> pixel0, pixel1;  // raw pixels in cam0 and cam1
  std::vector<Eigen::Vector3d> point_cam0;      // triangulated, cam0 frame, metres
  std::vector<double> disparity_px;             // rectified
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> rgb;  // colour at pixel0
  cv::Mat descriptors;                                 // ORB of cam0, one row per feature
  std::size_t keypoints = 0;                           // detected before matching
  std::size_t size() const { return pixel0.size(); }
};

// `image0`, `image1`: 8-bit BGR or grey frames of the rig's cameras.
// Throws flue::InputError for images whose size differs from the calibration or
// a rectification without remap tables.
StereoFeatures ExtractStereoFeatures(const cv::Mat& image0, const cv::Mat& image1,
                                     const io::StereoRig& rig,
                                     const io::StereoRectification& rectification,
                                     const StereoFeatureOptions& options);

}  // namespace flue::recon
