#include "io/stereo_rig.h"

#include <algorithm>
#include <cmath>

#include "io/error.h"

namespace flue::io {

namespace {

// Rotation taking cam0 coordinates to the rectified frame: one rectified axis
// along the baseline (signed to stay close to the original axis, so the images
// are not flipped), z the mean optical axis made orthogonal to it.
Eigen::Matrix3d RectifyingRotation(const Eigen::Vector3d& baseline_dir,
                                   const Eigen::Vector3d& mean_z, DisparityAxis axis) {
  Eigen::Vector3d z = mean_z - mean_z.dot(baseline_dir) * baseline_dir;
  if (z.norm() < 1e-9) throw InputError("stereo baseline is parallel to the optical axis");
  z.normalize();
  Eigen::Matrix3d rect_from_cam0;
  if (axis == DisparityAxis::kRows) {
    const Eigen::Vector3d x = baseline_dir.x() >= 0 ? baseline_dir : -baseline_dir;
    rect_from_cam0.row(0) = x.transpose();
    rect_from_cam0.row(1) = z.cross(x).transpose();
  } else {
    const Eigen::Vector3d y = baseline_dir.y() >= 0 ? baseline_dir : -baseline_dir;
    rect_from_cam0.row(0) = y.cross(z).transpose();
    rect_from_cam0.row(1) = y.transpose();
  }
  rect_from_cam0.row(2) = z.transpose();
  return rect_from_cam0;
}

}  // namespace

StereoRectification RectifyStereo(const StereoRig& rig, const RectificationOptions& options) {
  if (!(options.focal_scale > 0 && options.focal_scale <= 4)) {
    throw InputError("rectification focal_scale must be in (0, 4]");
  }
  if (options.width < 0 || options.height < 0) {
    throw InputError("rectified image size must not be negative");
  }
  const Eigen::Matrix3d cam1_r_cam0 = rig.cam1_from_cam0.linear();
  // Centre of cam1 in cam0 coordinates.
  const Eigen::Vector3d c1 = -cam1_r_cam0.transpose() * rig.cam1_from_cam0.translation();
  const double baseline = c1.norm();
  if (!(baseline > 1e-6)) throw InputError("stereo baseline is zero; check cam1_from_cam0");
  const Eigen::Vector3d dir = c1 / baseline;

  StereoRectification out;
  out.axis = options.axis;
  if (out.axis == DisparityAxis::kAuto) {
    out.axis =
        std::abs(dir.x()) >= std::abs(dir.y()) ? DisparityAxis::kRows : DisparityAxis::kColumns;
  }
  // Optical axis of cam1 expressed in cam0 coordinates, averaged with cam0's.
  const Eigen::Vector3d mean_z =
      Eigen::Vector3d::UnitZ() + cam1_r_cam0.transpose() * Eigen::Vector3d::UnitZ();
  out.rect0_from_cam0 = RectifyingRotation(dir, mean_z, out.axis);
  out.rect1_from_cam1 = out.rect0_from_cam0 * cam1_r_cam0.transpose();
  out.cam1_in_rect0 = out.rect0_from_cam0 * c1;

  const int width = options.width > 0 ? options.width : rig.cam0.width();
  const int height = options.height > 0 ? options.height : rig.cam0.height();
  const auto& k0 = rig.cam0.intrinsics();
  const auto& k1 = rig.cam1.intrinsics();
  const double focal = options.focal_scale * std::min({k0.fx, k0.fy, k1.fx, k1.fy});
  out.rectified = Camera(width, height, {focal, focal, (width - 1) / 2.0, (height - 1) / 2.0});
  if (options.compute_maps) {
    out.maps0 = UndistortRectifyMaps(rig.cam0, out.rect0_from_cam0, out.rectified);
    out.maps1 = UndistortRectifyMaps(rig.cam1, out.rect1_from_cam1, out.rectified);
  }
  return out;
}

}  // namespace flue::io
