#include "io/camera.h"

#include <cmath>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::io {

std::optional<DistortionModel> ParseDistortionModel(const std::string& name) {
  if (name == "none") return DistortionModel::kNone;
  if (name == "radtan" || name == "radial-tangential") return DistortionModel::kRadTan;
  if (name == "equidistant") return DistortionModel::kEquidistant;
  return std::nullopt;
}

std::string KalibrName(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone:
      return "none";
    case DistortionModel::kRadTan:
      return "radtan";
    case DistortionModel::kEquidistant:
      return "equidistant";
  }
  return "none";
}

int CoefficientCount(DistortionModel model) { return model == DistortionModel::kNone ? 0 : 4; }

Camera::Camera(int width, int height, const PinholeIntrinsics& intrinsics, DistortionModel model,
               std::vector<double> coeffs)
    : width_(width),
      height_(height),
      intrinsics_(intrinsics),
      model_(model),
      coeffs_(std::move(coeffs)) {
  if (width_ <= 0 || height_ <= 0) {
    throw InputError("camera resolution " + std::to_string(width_) + "x" + std::to_string(height_) +
                     " is not positive");
  }
  const auto& k = intrinsics_;
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 0 && k.fy > 0 &&
        k.fx <= kMaxFocalLengthPx && k.fy <= kMaxFocalLengthPx)) {
    throw InputError("focal lengths fx=" + FormatDouble(k.fx) + " fy=" + FormatDouble(k.fy) +
                     " must be positive and at most " + FormatDouble(kMaxFocalLengthPx) + " px");
  }
  if (!(std::isfinite(k.cx) && std::isfinite(k.cy))) {
    throw InputError("principal point is not finite");
  }
  if (model_ == DistortionModel::kNone && coeffs_.empty()) return;
  if (static_cast<int>(coeffs_.size()) != CoefficientCount(model_)) {
    throw InputError(KalibrName(model_) + " distortion takes " +
                     std::to_string(CoefficientCount(model_)) + " coefficients, got " +
                     std::to_string(coeffs_.size()));
  }
  for (std::size_t i = 0; i < coeffs_.size(); ++i) {
    if (!std::isfinite(coeffs_[i])) throw InputError("distortion coefficient is not finite");
    if (std::abs(coeffs_[i]) > kMaxDistortionCoefficient)
      throw InputError("distortion coefficient " + std::to_string(i + 1) + " is " +
                       FormatDouble(coeffs_[i]) + ", beyond +-" +
                       FormatDouble(kMaxDistortionCoefficient) + " (no lens distorts so)");
  }
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = intrinsics_.fx;
  k(1, 1) = intrinsics_.fy;
  k(0, 2) = intrinsics_.cx;
  k(1, 2) = intrinsics_.cy;
  return k;
}

bool Camera::Contains(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < width_ - 0.5 &&
         pixel.y() < height_ - 0.5;
}

namespace {

// Distorted point and its 2x2 Jacobian with respect to the undistorted point.
Eigen::Vector2d DistortWithJacobian(DistortionModel model, const std::vector<double>& c,
                                    const Eigen::Vector2d& p, Eigen::Matrix2d* jacobian) {
  const double x = p.x(), y = p.y();
  if (model == DistortionModel::kRadTan) {
    const double k1 = c[0], k2 = c[1], p1 = c[2], p2 = c[3];
    const double r2 = x * x + y * y;
    const double radial = 1 + k1 * r2 + k2 * r2 * r2;
    const double d_radial = k1 + 2 * k2 * r2;  // d radial / d r2
    Eigen::Vector2d out(x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                        y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
    if (jacobian) {
      (*jacobian)(0, 0) = radial + 2 * x * x * d_radial + 2 * p1 * y + 6 * p2 * x;
      (*jacobian)(0, 1) = 2 * x * y * d_radial + 2 * p1 * x + 2 * p2 * y;
      (*jacobian)(1, 0) = 2 * x * y * d_radial + 2 * p1 * x + 2 * p2 * y;
      (*jacobian)(1, 1) = radial + 2 * y * y * d_radial + 6 * p1 * y + 2 * p2 * x;
    }
    return out;
  }
  if (model == DistortionModel::kEquidistant) {
    const double r = std::sqrt(x * x + y * y);
    if (r < 1e-12) {
      if (jacobian) jacobian->setIdentity();
      return p;
    }
    const double th = std::atan(r), th2 = th * th;
    const double poly = 1 + th2 * (c[0] + th2 * (c[1] + th2 * (c[2] + th2 * c[3])));
    const double th_d = th * poly;
    const double scale = th_d / r;
    if (jacobian) {
      // d th_d / d r = (poly + th * d poly/d th) * d th / d r
      const double d_poly = th * (2 * c[0] + th2 * (4 * c[1] + th2 * (6 * c[2] + th2 * 8 * c[3])));
      const double d_thd_dr = (poly + th * d_poly) / (1 + r * r);
      const double d_scale_dr = (d_thd_dr - scale) / r;
      const Eigen::Vector2d u = p / r;
      *jacobian = scale * Eigen::Matrix2d::Identity() + d_scale_dr * r * (u * u.transpose());
    }
    return scale * p;
  }
  if (jacobian) jacobian->setIdentity();
  return p;
}

}  // namespace

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& undistorted) const {
  return DistortWithJacobian(model_, coeffs_, undistorted, nullptr);
}

Eigen::Vector2d Camera::Undistort(const Eigen::Vector2d& distorted) const {
  if (model_ == DistortionModel::kNone || coeffs_.empty()) return distorted;
  Eigen::Vector2d p = distorted;
  for (int iter = 0; iter < 30; ++iter) {
    Eigen::Matrix2d jacobian;
    const Eigen::Vector2d residual = DistortWithJacobian(model_, coeffs_, p, &jacobian) - distorted;
    if (residual.squaredNorm() < 1e-26) break;
    p -= jacobian.lu().solve(residual);
  }
  return p;
}

std::optional<Eigen::Vector2d> Camera::Project(const Eigen::Vector3d& p_in_cam) const {
  if (!(p_in_cam.z() > 0)) return std::nullopt;
  const Eigen::Vector2d d = Distort(p_in_cam.head<2>() / p_in_cam.z());
  return Eigen::Vector2d(intrinsics_.fx * d.x() + intrinsics_.cx,
                         intrinsics_.fy * d.y() + intrinsics_.cy);
}

Eigen::Vector3d Camera::Unproject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d d((pixel.x() - intrinsics_.cx) / intrinsics_.fx,
                          (pixel.y() - intrinsics_.cy) / intrinsics_.fy);
  const Eigen::Vector2d u = Undistort(d);
  return {u.x(), u.y(), 1.0};
}

RemapTables UndistortRectifyMaps(const Camera& camera, const Eigen::Matrix3d& target_from_camera,
                                 const Camera& target) {
  RemapTables tables{cv::Mat(target.height(), target.width(), CV_32FC1),
                     cv::Mat(target.height(), target.width(), CV_32FC1),
                     cv::Mat(target.height(), target.width(), CV_8UC1)};
  const float w = static_cast<float>(camera.width()) - 0.5f;
  const float h = static_cast<float>(camera.height()) - 0.5f;
  const Eigen::Matrix3d camera_from_target_pixel =
      target_from_camera.transpose() * target.K().inverse();
  cv::parallel_for_(cv::Range(0, target.height()), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      auto* mx = tables.map_x.ptr<float>(v);
      auto* my = tables.map_y.ptr<float>(v);
      auto* shows = tables.shows.ptr<std::uint8_t>(v);
      for (int u = 0; u < target.width(); ++u) {
        const auto pixel = camera.Project(camera_from_target_pixel * Eigen::Vector3d(u, v, 1));
        mx[u] = pixel ? static_cast<float>(pixel->x()) : -1.f;
        my[u] = pixel ? static_cast<float>(pixel->y()) : -1.f;
        shows[u] = mx[u] >= -0.5f && mx[u] <= w && my[u] >= -0.5f && my[u] <= h ? 255 : 0;
      }
    }
  });
  return tables;
}

}  // namespace flue::io
