#pragma once

// The bundle adjustment's reprojection residual with analytic derivatives: a
// world point through a keyframe's cam0_from_world and the camera's
// cam_from_cam0 (identity for cam0) into its distorted pixel, minus the observed
// pixel. The hot path of every pass (hundreds of thousands of residuals, each
// evaluated every iteration): automatic differentiation carried 10-18 partials
// through every operation, these are the chain rule's few products. The
// distortion's own 2x6 derivative (x, y and its four coefficients) still comes
// from Jets, so every model of io::DistortionModel is covered by one formula.
//
// Parameter blocks, in this order, are those the pass moves; the others are held
// at the numbers given to the constructor:
//   kPoint      point (3)
//   kPosePoint  rotation (4: Eigen quaternion x, y, z, w), translation (3), point (3)
//   kAll        rotation, translation, point, intrinsics (8: fx, fy, cx, cy, then the
//               model's coefficients, OpenCV's order)

#include <array>

#include <Eigen/Geometry>
#include <ceres/cost_function.h>

#include "io/camera.h"

namespace flue::recon {

class ReprojectionCost : public ceres::CostFunction {
 public:
  enum class Moves { kPoint, kPosePoint, kAll };
  static constexpr int kIntrinsics = 8;
  using Intrinsics = std::array<double, kIntrinsics>;

  // `cam0_from_world` is used by kPoint only, `intrinsics` by kPoint and kPosePoint.
  ReprojectionCost(Moves moves, const Eigen::Vector2d& pixel, io::DistortionModel model,
                   const Eigen::Isometry3d& cam_from_cam0, const Intrinsics& intrinsics,
                   const Eigen::Quaterniond& cam0_from_world_rotation = {1, 0, 0, 0},
                   const Eigen::Vector3d& cam0_from_world_translation = Eigen::Vector3d::Zero());

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Moves moves_;
  Eigen::Vector2d pixel_;
  io::DistortionModel model_;
  Eigen::Matrix3d cam_rotation_;
  Eigen::Vector3d cam_translation_;
  Intrinsics intrinsics_;
  Eigen::Quaterniond rotation_;
  Eigen::Vector3d translation_;
};

}  // namespace flue::recon
