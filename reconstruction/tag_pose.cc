#include "reconstruction/tag_pose.h"

#include <algorithm>
#include <cmath>

#include <ceres/autodiff_cost_function.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/solver.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "io/tag_corners.h"

namespace flue::recon {

namespace {

// The point about which a frame's pose is perturbed: map_from_body = (Exp(r) R0, t0 + p).
struct Linearisation {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
};

// PnP against the map: one mapped corner, the perturbation delta = (p, r) of map_from_body.
struct FrameCost {
  Eigen::Vector3d point_in_map;
  Eigen::Vector2d pixel;
  const io::Camera* camera;
  const Linearisation* at;
  Eigen::Isometry3d cam_from_body;
  template <typename T>
  bool operator()(const T* delta, T* r) const {
    T v[3], w[3];
    for (int i = 0; i < 3; ++i) v[i] = T(point_in_map[i]) - (T(at->translation[i]) + delta[i]);
    const T minus_r[3] = {-delta[3], -delta[4], -delta[5]};
    ceres::AngleAxisRotatePoint(minus_r, v, w);
    T p_cam[3];
    const Eigen::Matrix3d rcb = cam_from_body.linear() * at->rotation.transpose();
    for (int i = 0; i < 3; ++i) {
      p_cam[i] = T(cam_from_body.translation()[i]);
      for (int j = 0; j < 3; ++j) p_cam[i] += T(rcb(i, j)) * w[j];
    }
    return TagPixelResidual(*camera, p_cam, pixel, r);
  }
};

// Gauss-Newton (Ceres) of map_from_body over the given corners, from `initial`; the
// covariance sigma^2 (J^T J)^-1 with sigma^2 = SSR / (2N - 6).
TagPoseFit FitPoseOnce(const std::vector<Eigen::Vector3d>& points,
                       const std::vector<Eigen::Vector2d>& pixels, const io::Camera& camera,
                       const Eigen::Isometry3d& cam_from_body, const Eigen::Isometry3d& initial,
                       std::vector<double>* corner_px) {
  Linearisation at{initial.linear(), initial.translation()};
  double delta[6] = {0, 0, 0, 0, 0, 0};
  ceres::Problem problem;
  for (std::size_t i = 0; i < points.size(); ++i) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FrameCost, 2, 6>(
                                 new FrameCost{points[i], pixels[i], &camera, &at, cam_from_body}),
                             nullptr, delta);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 30;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  for (int round = 0; round < 2; ++round) {  // the second re-linearises at the solution
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    const Eigen::Vector3d r(delta[3], delta[4], delta[5]);
    if (r.norm() > 0) at.rotation = Eigen::AngleAxisd(r.norm(), r.normalized()) * at.rotation;
    at.translation += Eigen::Vector3d(delta[0], delta[1], delta[2]);
    std::fill(delta, delta + 6, 0.0);
  }
  TagPoseFit fit;
  fit.map_from_body = Eigen::Isometry3d::Identity();
  fit.map_from_body.linear() = at.rotation;
  fit.map_from_body.translation() = at.translation;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, &residuals, nullptr, &crs);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) j(row, crs.cols[k]) = crs.values[k];
  }
  double ssr = 0;
  for (const double e : residuals) ssr += e * e;
  const auto n = static_cast<double>(residuals.size());
  fit.rms_px = std::sqrt(ssr / std::max(1.0, n));
  const double sigma2 = ssr / std::max(1.0, n - 6);
  fit.covariance = sigma2 * (j.transpose() * j).inverse();
  corner_px->clear();
  for (std::size_t i = 0; i + 1 < residuals.size(); i += 2)
    corner_px->push_back(std::hypot(residuals[i], residuals[i + 1]));
  return fit;
}

}  // namespace

// Both cam_from_tag solutions of one detection by IPPE-square on the undistorted
// corners, the better first (a small tag seen head-on has two nearly equal ones: its
// tilt is ambiguous).
std::vector<Eigen::Isometry3d> CamFromTagCandidates(const TagDetection& d, const io::Camera& camera,
                                                    double size_m) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  const auto corners = io::TagCornersInTag(size_m);
  const io::PinholeIntrinsics& k = camera.intrinsics();
  for (int i = 0; i < 4; ++i) {
    object.emplace_back(corners[i].x(), corners[i].y(), 0);
    const Eigen::Vector2d n =
        camera.Undistort({(d.corners[i].x() - k.cx) / k.fx, (d.corners[i].y() - k.cy) / k.fy});
    image.emplace_back(n.x(), n.y());
  }
  std::vector<cv::Mat> rvecs, tvecs;
  cv::solvePnPGeneric(object, image, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvecs, tvecs, false,
                      cv::SOLVEPNP_IPPE_SQUARE);
  std::vector<Eigen::Isometry3d> out;
  for (std::size_t i = 0; i < rvecs.size(); ++i) {
    cv::Mat rm;
    cv::Rodrigues(rvecs[i], rm);
    Eigen::Matrix3d r;
    Eigen::Vector3d t;
    cv::cv2eigen(rm, r);
    cv::cv2eigen(tvecs[i], t);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = r;
    pose.translation() = t;
    out.push_back(pose);
  }
  return out;
}

std::optional<Eigen::Isometry3d> CamFromTag(const TagDetection& d, const io::Camera& camera,
                                            double size_m) {
  const auto both = CamFromTagCandidates(d, camera, size_m);
  if (both.empty()) return std::nullopt;
  return both.front();
}

// FitPoseOnce, then again without the corners further than outlier_px from the first fit
// (a corner the detector placed badly), when enough remain.
TagPoseFit FitBodyPose(const std::vector<Eigen::Vector3d>& points,
                       const std::vector<Eigen::Vector2d>& pixels, const io::Camera& camera,
                       const Eigen::Isometry3d& cam_from_body, const Eigen::Isometry3d& initial,
                       double outlier_px) {
  std::vector<double> error;
  TagPoseFit first = FitPoseOnce(points, pixels, camera, cam_from_body, initial, &error);
  std::vector<Eigen::Vector3d> kept_points;
  std::vector<Eigen::Vector2d> kept_pixels;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (error[i] > outlier_px) continue;
    kept_points.push_back(points[i]);
    kept_pixels.push_back(pixels[i]);
  }
  if (kept_points.size() == points.size() || kept_points.size() < 4) return first;
  return FitPoseOnce(kept_points, kept_pixels, camera, cam_from_body, first.map_from_body, &error);
}
}  // namespace flue::recon
