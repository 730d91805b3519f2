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

// Largest |x| and |y| (pixels from the centre, at focal length `focal`) of
// `camera`'s border pixels seen through `target_from_camera`.
Eigen::Vector2d BorderExtent(const Camera& camera, const Eigen::Matrix3d& target_from_camera,
                             double focal) {
  Eigen::Vector2d extent = Eigen::Vector2d::Zero();
  const auto add = [&](double x, double y) {
    const Eigen::Vector3d r = target_from_camera * camera.Unproject({x, y});
    if (r.z() <= 1e-6 * r.norm()) return;  // beyond 90 degrees: no pinhole holds it
    extent = extent.cwiseMax(Eigen::Vector2d(std::abs(r.x() / r.z()), std::abs(r.y() / r.z())));
  };
  const double w = camera.width() - 0.5, h = camera.height() - 0.5;
  for (double x = -0.5; x <= w; x += 1) add(x, -0.5), add(x, h);
  for (double y = -0.5; y <= h; y += 1) add(-0.5, y), add(w, y);
  return focal * extent;
}

}  // namespace

StereoRectification RectifyStereo(const StereoRig& rig, const RectificationOptions& options) {
  if (!(options.focal_scale > 0 && options.focal_scale <= 4)) {
    throw InputError("rectification focal_scale must be in (0, 4]");
  }
  if (!(options.max_growth >= 1 && options.max_growth <= 4)) {
    throw InputError("rectification max_growth must be in [1, 4]");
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

  int width = options.width > 0 ? options.width : rig.cam0.width();
  int height = options.height > 0 ? options.height : rig.cam0.height();
  const auto& k0 = rig.cam0.intrinsics();
  const auto& k1 = rig.cam1.intrinsics();
  const double focal = options.focal_scale * std::min({k0.fx, k0.fy, k1.fx, k1.fy});
  if (options.cover_input) {
    // Pixel centres run from 0 to size - 1 around the centre (size - 1) / 2.
    const Eigen::Vector2d extent =
        BorderExtent(rig.cam0, out.rect0_from_cam0, focal)
            .cwiseMax(BorderExtent(rig.cam1, out.rect1_from_cam1, focal));
    // Even growth, and at most max_growth times the size: a wide-angle lens's
    // border rays reach far out in a pinhole image (a fisheye's rays near 90
    // degrees without bound), and what lies beyond is lost as without cover_input.
    const auto grown = [&](int size, double half_extent) {
      const double cap = options.max_growth * size;
      const double needed = std::min(std::ceil(2 * half_extent) + 1, cap);
      if (needed <= size) return size;
      auto out_size = static_cast<int>(needed);
      if ((out_size - size) % 2 != 0) out_size += out_size + 1 <= cap ? 1 : -1;
      return out_size;
    };
    out.core = cv::Rect(0, 0, width, height);
    width = grown(width, extent.x());
    height = grown(height, extent.y());
    out.core.x = (width - out.core.width) / 2;
    out.core.y = (height - out.core.height) / 2;
  } else {
    out.core = cv::Rect(0, 0, width, height);
  }
  out.rectified = Camera(width, height, {focal, focal, (width - 1) / 2.0, (height - 1) / 2.0});
  if (options.compute_maps) {
    out.maps0 = UndistortRectifyMaps(rig.cam0, out.rect0_from_cam0, out.rectified);
    out.maps1 = UndistortRectifyMaps(rig.cam1, out.rect1_from_cam1, out.rectified);
  }
  return out;
}

}  // namespace flue::io
