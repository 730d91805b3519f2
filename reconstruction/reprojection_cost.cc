#include "reconstruction/reprojection_cost.h"

#include <ceres/jet.h>

#include "reconstruction/distortion.h"

namespace flue::recon {

ReprojectionCost::ReprojectionCost(Moves moves, const Eigen::Vector2d& pixel,
                                   io::DistortionModel model,
                                   const Eigen::Isometry3d& cam_from_cam0,
                                   const Intrinsics& intrinsics,
                                   const Eigen::Quaterniond& cam0_from_world_rotation,
                                   const Eigen::Vector3d& cam0_from_world_translation)
    : moves_(moves),
      pixel_(pixel),
      model_(model),
      cam_rotation_(cam_from_cam0.linear()),
      cam_translation_(cam_from_cam0.translation()),
      intrinsics_(intrinsics),
      rotation_(cam0_from_world_rotation),
      translation_(cam0_from_world_translation) {
  set_num_residuals(2);
  auto* sizes = mutable_parameter_block_sizes();
  if (moves == Moves::kPoint) {
    *sizes = {3};
  } else if (moves == Moves::kPosePoint) {
    *sizes = {4, 3, 3};
  } else {
    *sizes = {4, 3, 3, kIntrinsics};
  }
}

bool ReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  const bool pose_moves = moves_ != Moves::kPoint;
  const double* q = pose_moves ? parameters[0] : rotation_.coeffs().data();
  const double* t = pose_moves ? parameters[1] : translation_.data();
  const double* point = pose_moves ? parameters[2] : parameters[0];
  const double* k = moves_ == Moves::kAll ? parameters[3] : intrinsics_.data();

  // Eigen's q * p: p + 2 w (u x p) + 2 u x (u x p), u the vector part.
  const Eigen::Map<const Eigen::Vector3d> u(q), p(point), translation(t);
  const double w = q[3];
  const Eigen::Vector3d uxp = u.cross(p);
  const Eigen::Vector3d in_cam0 = p + 2 * w * uxp + 2 * u.cross(uxp) + translation;
  const Eigen::Vector3d in_cam = cam_rotation_ * in_cam0 + cam_translation_;
  if (in_cam.z() <= 1e-6) return false;
  const double iz = 1 / in_cam.z();
  const double x = in_cam.x() * iz, y = in_cam.y() * iz;

  // The distortion and its partials in x, y and the four coefficients.
  using Jet = ceres::Jet<double, 6>;
  const Jet d[4] = {Jet(k[4], 2), Jet(k[5], 3), Jet(k[6], 4), Jet(k[7], 5)};
  Jet xd, yd;
  Distort(model_, d, Jet(x, 0), Jet(y, 1), &xd, &yd);
  residuals[0] = k[0] * xd.a + k[2] - pixel_.x();
  residuals[1] = k[1] * yd.a + k[3] - pixel_.y();
  if (!jacobians) return true;

  // d residual / d in_cam: diag(fx, fy) * d(xd, yd)/d(x, y) * d(x, y)/d in_cam.
  Eigen::Matrix2d dd;
  dd << k[0] * xd.v[0], k[0] * xd.v[1], k[1] * yd.v[0], k[1] * yd.v[1];
  Eigen::Matrix<double, 2, 3> projection;
  projection << iz, 0, -x * iz, 0, iz, -y * iz;
  const Eigen::Matrix<double, 2, 3> d_cam0 = dd * projection * cam_rotation_;

  using Row2x3 = Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>>;
  const int point_block = pose_moves ? 2 : 0;
  if (jacobians[point_block]) {
    // in_cam0 is linear in p: I + 2 w [u]x + 2 [u]x^2 (the rotation for a unit q).
    Eigen::Matrix3d ux;
    ux << 0, -u.z(), u.y(), u.z(), 0, -u.x(), -u.y(), u.x(), 0;
    const Eigen::Matrix3d m = Eigen::Matrix3d::Identity() + 2 * w * ux + 2 * ux * ux;
    Row2x3 j(jacobians[point_block]);
    j = d_cam0 * m;
  }
  if (pose_moves) {
    if (jacobians[0]) {
      // d in_cam0 / d u = -2 w [p]x + 2 ((u.p) I + u p^T - 2 p u^T); d / d w = 2 (u x p).
      Eigen::Matrix3d px;
      px << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
      Eigen::Matrix<double, 3, 4> dq;
      dq.leftCols<3>() = -2 * w * px + 2 * (u.dot(p) * Eigen::Matrix3d::Identity() +
                                            u * p.transpose() - 2 * p * u.transpose());
      dq.col(3) = 2 * uxp;
      Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> j(jacobians[0]);
      j = d_cam0 * dq;
    }
    if (jacobians[1]) {
      Row2x3 j(jacobians[1]);
      j = d_cam0;
    }
  }
  if (moves_ == Moves::kAll && jacobians[3]) {
    Eigen::Map<Eigen::Matrix<double, 2, kIntrinsics, Eigen::RowMajor>> j(jacobians[3]);
    j.setZero();
    j(0, 0) = xd.a;
    j(0, 2) = 1;
    j(1, 1) = yd.a;
    j(1, 3) = 1;
    for (int i = 0; i < 4; ++i) {
      j(0, 4 + i) = k[0] * xd.v[2 + i];
      j(1, 4 + i) = k[1] * yd.v[2 + i];
    }
  }
  return true;
}

}  // namespace flue::recon
