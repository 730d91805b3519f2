#pragma once

// Map points of one stereo keyframe: Shi-Tomasi corners spread over rectified
// cam0 (on a lightly smoothed image: the wall's grain, not the sensor noise, and
// not only the mortar lines, along which points slide). Each corner's disparity
// comes from semi-global matching (OpenCV SGBM: its smoothness term resolves the
// repetitive masonry that defeats a lone patch or descriptor), refined to
// sub-pixel by normalised cross-correlation in a few pixels around it, and the
// point is triangulated from the calibrated baseline. Pixels are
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
  int max_features = 2000;        // corners per image
  double min_distance = 0.012;    // between corners, fraction of the image width
  double corner_quality = 0.001;  // Shi-Tomasi, relative to the best corner
  double smoothing_px = 1.0;      // Gaussian sigma before detection
  double min_depth_m = 0.3, max_depth_m = 8.0;
  int patch_px = 11;              // correlation window (odd)
  double min_correlation = 0.3;   // NCC around the SGBM match; only drops its worst
  int refine_px = 2;              // NCC search around the SGBM disparity
  int dense_stride_px = 8;        // also keep a point per block of SGBM's on this grid; 0: none
  double dense_min_valid = 0.25;  // ... where at least this fraction of the block matched
  // SGBM's matching block (odd) and the clip of its x-derivative prefilter
  // (OpenCV raises a cap below 15 to 15; 63 is the largest, what OpenCV's
  // samples use). How they were chosen: docs/tuning.md.
  int sgbm_block_px = 7;
  int sgbm_prefilter_cap = 63;
  // SGBM's match filters: uniqueness margin (%), speckle regions smaller than
  // this many px are dropped (0: off), left-right check tolerance (px, -1: off).
  int sgbm_uniqueness = 5;
  int sgbm_uniqueness_narrow = 15;  // ... when the range is the coarse cluster's (docs/tuning.md)
  int sgbm_speckle_px = 100;
  int sgbm_left_right_px = 1;
  // Narrow the disparity range by a pass at 1/4 size: stereo in less than half
  // the time, at a small cost in accuracy (docs/tuning.md).
  bool coarse_range = true;
  // ... from the coarse pass's main cluster of disparities (the wall), not its
  // 1-99 % span, which aliasing and the border widen (docs/tuning.md).
  bool coarse_cluster = true;
  // SGBM runs at this pyramid level (0: full size, 1: half, 2: quarter; the
  // block is in that level's pixels), the feature disparities are refined at
  // full size (docs/tuning.md).
  int sgbm_level = 0;
  // SGBM matches the images divided by their Gaussian mean of this sigma
  // (x width; 0: the images as they are), so the LED's fall-off and the
  // vignetting do not decide the match (docs/tuning.md).
  double sgbm_flatten = 0.02;
  std::string Check() const;
};

struct StereoFeatures {
  std::vector<Eigen::Vector2d> pixel0, pixel1;         // raw pixels in cam0 and cam1
  std::vector<Eigen::Vector3d> point_cam0;             // triangulated, cam0 frame, metres
  std::vector<double> disparity_px;                    // rectified
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> rgb;  // colour at pixel0
  std::size_t corners = 0;                             // detected before matching
  // SGBM's points on a regular grid (cam0 frame), for meshing: far denser than
  // the features, not tracked. One per grid block: the median of the block's
  // disparities, at the mean of their pixels.
  std::vector<Eigen::Vector3d> dense_cam0;
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> dense_rgb;
  std::size_t size() const { return pixel0.size(); }
};

// `image0`, `image1`: 8-bit BGR or grey frames of the rig's cameras.
// Throws flue::InputError for images whose size differs from the calibration or
// a rectification without remap tables.
StereoFeatures ExtractStereoFeatures(const cv::Mat& image0, const cv::Mat& image1,
                                     const io::StereoRig& rig,
                                     const io::StereoRectification& rectification,
                                     const StereoFeatureOptions& options);

// Dense depth of rectified cam0 from the same SGBM pass (coarse range,
// flat-fielding, padding) as the features: metres along rectified cam0's z,
// NaN where SGBM found no match, at SGBM's 1/16 px disparity steps. (Refining
// each disparity by NCC over 9 x 9 px changed nothing on the mock-up: the
// error there is the images' noise, not the steps.) `colour` is rectified cam0
// (BGR, or grey for grey input). Same errors as above.
struct RectifiedDepth {
  cv::Mat depth_m;  // CV_32F, the rectified camera's size
  cv::Mat colour;   // CV_8UC3 or CV_8UC1, same size
};
RectifiedDepth ComputeRectifiedDepth(const cv::Mat& image0, const cv::Mat& image1,
                                     const io::StereoRig& rig,
                                     const io::StereoRectification& rectification,
                                     const StereoFeatureOptions& options);

}  // namespace flue::recon
