#pragma once

// Pinhole camera with the distortion models Kalibr writes:
//   radtan      (distortion_coeffs [k1, k2, p1, p2]), Brown-Conrady as in OpenCV;
//   equidistant (distortion_coeffs [k1, k2, k3, k4]), Kannala-Brandt as in
//               OpenCV's fisheye module: theta_d = theta (1 + k1 theta^2 + ... + k4 theta^8).
// Pixel convention: (0, 0) is the centre of the top-left pixel (OpenCV, Kalibr).
// Points are in the camera frame: z along the optical axis, x right, y down.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace flue::io {

enum class DistortionModel { kNone, kRadTan, kEquidistant };

// Kalibr's names: "none", "radtan", "equidistant". EuRoC's sensor.yaml says
// "radial-tangential"; both are accepted. Returns nullopt for anything else.
std::optional<DistortionModel> ParseDistortionModel(const std::string& name);
std::string KalibrName(DistortionModel model);
// Number of coefficients the model takes (0, 4, 4).
int CoefficientCount(DistortionModel model);

struct PinholeIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

// Beyond these no lens is described: a coefficient of 1e300 passed every check
// once. Real radtan and equidistant coefficients stay within a few units.
inline constexpr double kMaxDistortionCoefficient = 100;
inline constexpr double kMaxFocalLengthPx = 1e7;

class Camera {
 public:
  // Throws flue::InputError when the size, intrinsics or coefficients are not
  // usable (non-positive focal length or one beyond kMaxFocalLengthPx, wrong
  // coefficient count, non-finite values, a coefficient beyond
  // +-kMaxDistortionCoefficient).
  Camera(int width, int height, const PinholeIntrinsics& intrinsics,
         DistortionModel model = DistortionModel::kNone, std::vector<double> coeffs = {});

  int width() const { return width_; }
  int height() const { return height_; }
  const PinholeIntrinsics& intrinsics() const { return intrinsics_; }
  DistortionModel model() const { return model_; }
  const std::vector<double>& coeffs() const { return coeffs_; }
  Eigen::Matrix3d K() const;

  // Pixel of a point in front of the camera (z > 0); nullopt behind it. The pixel
  // may lie outside the image; test with Contains().
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_in_cam) const;
  // Ray through a pixel, scaled to z = 1.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel) const;
  bool Contains(const Eigen::Vector2d& pixel) const;

  // Normalised image coordinates (x/z, y/z) -> distorted normalised coordinates.
  Eigen::Vector2d Distort(const Eigen::Vector2d& undistorted) const;
  // Inverse of Distort by Gauss-Newton; exact to ~1e-12 inside the image.
  Eigen::Vector2d Undistort(const Eigen::Vector2d& distorted) const;

 private:
  int width_;
  int height_;
  PinholeIntrinsics intrinsics_;
  DistortionModel model_;
  std::vector<double> coeffs_;
};

// Remap tables (CV_32FC1, for cv::remap) that resample `camera` into an ideal
// pinhole camera `target` (no distortion) rotated by `target_from_camera`.
// Pixels whose ray misses the source camera map to -1.
struct RemapTables {
  cv::Mat map_x;
  cv::Mat map_y;
  // CV_8UC1, 255 where the pixel shows the source camera (its source lies
  // within the image), 0 where cv::remap fills it in.
  cv::Mat shows;
};
RemapTables UndistortRectifyMaps(const Camera& camera, const Eigen::Matrix3d& target_from_camera,
                                 const Camera& target);

}  // namespace flue::io
