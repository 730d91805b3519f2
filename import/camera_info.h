#pragma once

// sensor_msgs/CameraInfo -> the camera models flue's camchain holds (Kalibr's):
//   plumb_bob [k1 k2 t1 t2 k3], k3 = 0        -> radtan [k1 k2 t1 t2]
//   rational_polynomial [k1 k2 p1 p2 k3..k6], k3..k6 = 0 -> radtan
//   equidistant [k1 k2 k3 k4]                -> equidistant
//   no coefficients, or all zero             -> none
// K gives fx, fy, cx, cy of the raw (distorted) image, as ROS defines it.

#include <optional>

#include <Eigen/Geometry>

#include "import/ros_types.h"
#include "io/camera.h"

namespace flue::import {

// flue::InputError naming the model and the coefficient for a distortion flue
// cannot represent (a non-zero k3, an unknown model) or unusable intrinsics.
io::Camera CameraFromInfo(const RosCameraInfo& info);

// cam1_from_cam0 of a stereo pair calibrated by ROS (camera_calibration): each
// camera's R rotates it into the common rectified frame, and cam1's P holds
// Tx = -fx' * baseline (Ty = -fy' * baseline for a vertical pair). nullopt when
// cam1's P has no baseline (Tx = Ty = 0) or R is
// not a rotation.
std::optional<Eigen::Isometry3d> StereoFromInfo(const RosCameraInfo& cam0,
                                                const RosCameraInfo& cam1);

}  // namespace flue::import
