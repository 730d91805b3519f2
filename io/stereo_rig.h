#pragma once

// A calibrated stereo pair and its rectification. The rectification works for
// any baseline direction: flue's rig stacks the cameras vertically and turns each
// 90 degrees about its optical axis, so the baseline runs along the image x axis;
// a rig whose baseline runs along image y is rectified with disparity along
// columns instead, keeping the images upright.

#include <Eigen/Geometry>

#include "io/camera.h"

namespace flue::io {

struct StereoRig {
  Camera cam0;
  Camera cam1;
  Eigen::Isometry3d cam1_from_cam0 = Eigen::Isometry3d::Identity();

  double BaselineM() const { return cam1_from_cam0.translation().norm(); }
};

enum class DisparityAxis {
  kAuto,     // the image axis closer to the baseline
  kRows,     // rectified x along the baseline: matches lie on the same row
  kColumns,  // rectified y along the baseline: matches lie on the same column
};

struct RectificationOptions {
  DisparityAxis axis = DisparityAxis::kAuto;
  // Size of the rectified images; 0 keeps cam0's.
  int width = 0;
  int height = 0;
  // Focal length of the rectified cameras relative to the smaller input focal
  // length; < 1 keeps more of the distorted border. Range (0, 4].
  double focal_scale = 1.0;
  // Grow the rectified images (focal length and centre kept) until every pixel
  // of both input images lands inside them. Without it a distorted lens's
  // border, or a rig's relative rotation, falls outside: harmless where other
  // views cover it, lost at the edge of a flight's coverage. The growth on
  // each axis is even, so the image of the requested size is a crop of the
  // grown one at whole pixels (StereoRectification::core).
  bool cover_input = false;
  // ... but to at most this many times the size on each axis, [1, 4].
  double max_growth = 1.5;
  // Also compute cv::remap tables (costs one projection per pixel).
  bool compute_maps = true;
};

struct StereoRectification {
  DisparityAxis axis = DisparityAxis::kRows;  // never kAuto
  Eigen::Matrix3d rect0_from_cam0 = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d rect1_from_cam1 = Eigen::Matrix3d::Identity();
  // The rectified cameras: same pinhole intrinsics, no distortion, same
  // orientation, cam1 displaced along the disparity axis.
  Camera rectified{1, 1, {1, 1, 0, 0}};
  // Centre of rectified cam1 in rectified cam0 coordinates: (+-B, 0, 0) for kRows,
  // (0, +-B, 0) for kColumns. The sign tells which image is "left".
  Eigen::Vector3d cam1_in_rect0 = Eigen::Vector3d::Zero();
  // The rectified image of the requested size within `rectified`: the whole
  // image, or its centre when cover_input grew it (same pixels as without it).
  cv::Rect core;
  RemapTables maps0;
  RemapTables maps1;
};

// Throws flue::InputError when the baseline is zero or the options are out of range.
StereoRectification RectifyStereo(const StereoRig& rig, const RectificationOptions& options = {});

}  // namespace flue::io
