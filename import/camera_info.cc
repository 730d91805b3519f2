#include "import/camera_info.h"

#include <cmath>

#include "io/error.h"

namespace flue::import {

namespace {

bool AllZero(const std::vector<double>& d, std::size_t from) {
  for (std::size_t i = from; i < d.size(); ++i)
    if (d[i] != 0) return false;
  return true;
}

std::string List(const std::vector<double>& d) {
  std::string s = "[";
  for (std::size_t i = 0; i < d.size(); ++i) s += (i ? ", " : "") + std::to_string(d[i]);
  return s + "]";
}

Eigen::Matrix3d Rotation(const std::array<double, 9>& r) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = r[static_cast<std::size_t>(i)];
  return m;
}

}  // namespace

io::Camera CameraFromInfo(const RosCameraInfo& info) {
  const std::string& model = info.distortion_model;
  const std::vector<double>& d = info.d;
  io::DistortionModel kalibr = io::DistortionModel::kNone;
  std::vector<double> coeffs;
  if (d.empty() || AllZero(d, 0)) {
    kalibr = io::DistortionModel::kNone;
  } else if (model == "plumb_bob" || model == "rational_polynomial") {
    const std::size_t expected = model == "plumb_bob" ? 5 : 8;
    if (d.size() != expected && d.size() != 4)
      throw InputError("CameraInfo: " + model + " with " + std::to_string(d.size()) +
                       " coefficients " + List(d) + " (expected " + std::to_string(expected) +
                       ")");
    if (!AllZero(d, 4))
      throw InputError("CameraInfo: " + model + " coefficients " + List(d) +
                       " have radial terms beyond k2 (k3" +
                       (model == "rational_polynomial" ? std::string("..k6") : "") +
                       "), which Kalibr's radtan model flue uses cannot represent; give the "
                       "calibration with --calib camchain.yaml");
    kalibr = io::DistortionModel::kRadTan;
    coeffs.assign(d.begin(), d.begin() + 4);
  } else if (model == "equidistant") {
    if (d.size() != 4)
      throw InputError("CameraInfo: equidistant with " + std::to_string(d.size()) +
                       " coefficients " + List(d) + " (expected 4)");
    kalibr = io::DistortionModel::kEquidistant;
    coeffs = d;
  } else {
    throw InputError("CameraInfo: unknown distortion model '" + model +
                     "' (flue maps plumb_bob, rational_polynomial with k3..k6 zero, and "
                     "equidistant); give the calibration with --calib camchain.yaml");
  }
  io::PinholeIntrinsics k;
  k.fx = info.k[0];
  k.fy = info.k[4];
  k.cx = info.k[2];
  k.cy = info.k[5];
  try {
    return io::Camera(static_cast<int>(info.width), static_cast<int>(info.height), k, kalibr,
                      coeffs);
  } catch (const InputError& e) {
    throw InputError(std::string("CameraInfo: ") + e.what());
  }
}

std::optional<Eigen::Isometry3d> StereoFromInfo(const RosCameraInfo& cam0,
                                                const RosCameraInfo& cam1) {
  const double fx = cam1.p[0], tx = cam1.p[3], fy = cam1.p[5], ty = cam1.p[7];
  if (!(fx > 0) || !(fy > 0) || (tx == 0 && ty == 0) || !std::isfinite(tx) || !std::isfinite(ty))
    return std::nullopt;
  const Eigen::Matrix3d r0 = Rotation(cam0.r), r1 = Rotation(cam1.r);
  for (const Eigen::Matrix3d* r : {&r0, &r1})
    if (!((*r * r->transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6) ||
        !(std::abs(r->determinant() - 1) < 1e-6))
      return std::nullopt;
  // x_rect = R x_cam; rect1 = rect0 + (Tx / fx', Ty / fy', 0) (P1 = K' [I | t]; a
  // vertical pair has Ty = -fy' * baseline).
  Eigen::Isometry3d rect1_from_rect0 = Eigen::Isometry3d::Identity();
  rect1_from_rect0.translation() = Eigen::Vector3d(tx / fx, ty / fy, 0);
  Eigen::Isometry3d rect0_from_cam0 = Eigen::Isometry3d::Identity();
  rect0_from_cam0.linear() = r0;
  Eigen::Isometry3d rect1_from_cam1 = Eigen::Isometry3d::Identity();
  rect1_from_cam1.linear() = r1;
  return rect1_from_cam1.inverse() * rect1_from_rect0 * rect0_from_cam0;
}

}  // namespace flue::import
