#pragma once

// Camera poses from AprilTags (reconstruction/tag_map.h's building blocks): one tag's
// IPPE-square solutions, and map_from_body fitted to mapped corners through the lens
// model with its covariance.

#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "io/camera.h"
#include "reconstruction/distortion.h"
#include "reconstruction/tag_detection.h"

namespace flue::recon {

// Residual of a point in the camera frame against its observed pixel (io::Camera's
// model, templated for Jets).
template <typename T>
bool TagPixelResidual(const io::Camera& camera, const T* p_cam, const Eigen::Vector2d& pixel,
                      T* r) {
  if (!(p_cam[2] > T(1e-6))) return false;
  const T x = p_cam[0] / p_cam[2], y = p_cam[1] / p_cam[2];
  T xd = x, yd = y;  // set by Distort; initialised for the compiler
  Distort(camera.model(), camera.coeffs().data(), x, y, &xd, &yd);
  const io::PinholeIntrinsics& k = camera.intrinsics();
  r[0] = k.fx * xd + k.cx - pixel.x();
  r[1] = k.fy * yd + k.cy - pixel.y();
  return true;
}

// Both cam_from_tag solutions of one detection by IPPE-square on the undistorted
// corners, the better first (a small tag seen head-on has two nearly equal ones: its
// tilt is ambiguous). Empty when OpenCV finds none.
std::vector<Eigen::Isometry3d> CamFromTagCandidates(const TagDetection& detection,
                                                    const io::Camera& camera, double size_m);
// The better of them.
std::optional<Eigen::Isometry3d> CamFromTag(const TagDetection& detection, const io::Camera& camera,
                                            double size_m);

struct TagPoseFit {
  Eigen::Isometry3d map_from_body = Eigen::Isometry3d::Identity();
  // Order x, y, z, rx, ry, rz: map_from_body' = (Exp(r) R, p + dp); sigma^2 (J^T J)^-1
  // with sigma^2 = SSR / (2N - 6).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  double rms_px = 0;
};

// map_from_body from corners in the map and their pixels (at least 4), from `initial`,
// by Gauss-Newton (Ceres); fitted again without the corners further than outlier_px
// from the first fit (a corner the detector placed badly), when 4 or more remain.
TagPoseFit FitBodyPose(const std::vector<Eigen::Vector3d>& points,
                       const std::vector<Eigen::Vector2d>& pixels, const io::Camera& camera,
                       const Eigen::Isometry3d& cam_from_body, const Eigen::Isometry3d& initial,
                       double outlier_px);

}  // namespace flue::recon
