#pragma once

// CPU ray caster for the chimney model: one ray per pixel through the real lens
// model, exact intersection with the wall height field, LED lighting beside the
// lens (falling off with distance squared and with incidence), lens vignetting
// from a known radial model, fixed exposure, shot and read noise, optional
// motion blur. Deterministic: the noise is keyed by (seed, frame, camera, pixel).

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "io/camera.h"
#include "simulation/chimney.h"

namespace flue::sim {

// V(r) = 1 + k1 r^2 + k2 r^4 + k3 r^6, r = distance from (cx, cy) / half the image
// diagonal. The attenuation multiplies the irradiance; the ground truth of the
// devignetting issue.
struct Vignetting {
  double k1 = -0.30, k2 = 0.06, k3 = -0.02;
  double cx = 0, cy = 0;
  double norm_px = 1;
  double At(double u, double v) const;
  cv::Mat GainImage(int width, int height) const;  // CV_32FC1
};
// The model for a camera: centred on its principal point.
Vignetting VignettingFor(const io::Camera& camera, double k1, double k2, double k3);

struct ImageFormation {
  double led_power = 2.25;  // irradiance 1 at 1.5 m, normal incidence
  double ambient = 0.02;
  double exposure = 0.85;  // linear scale to full range
  bool noise = true;
  double read_noise_dn = 1.2;
  double shot_noise_dn2 = 0.04;  // variance per DN of signal
  int blur_samples = 1;          // > 1: average that many poses over the exposure
  double exposure_s = 0.004;
  bool vignetting = true;
  // Rays per pixel along each axis (a pixel integrates light over its area, so
  // edges land at their sub-pixel place); 1 casts one ray through the centre.
  int supersample = 1;
  cv::Rect region;  // render only this part of the image; empty = all
  // The part of a width x height image that is rendered.
  cv::Rect RegionIn(int width, int height) const {
    const cv::Rect all(0, 0, width, height);
    return region.empty() ? all : (region & all);
  }
};

// Unit rays through each pixel of a camera, in its frame; built once per camera.
class RayTable {
 public:
  explicit RayTable(const io::Camera& camera);
  int width() const { return width_; }
  int height() const { return height_; }
  const Eigen::Vector3f& At(int u, int v) const {
    return rays_[static_cast<std::size_t>(v) * width_ + u];
  }
  const io::Camera& camera() const { return camera_; }

 private:
  io::Camera camera_;
  int width_, height_;
  std::vector<Eigen::Vector3f> rays_;
};

// world_from_cam at a time offset (seconds) from the frame time, for motion blur.
using PoseAt = std::function<Eigen::Isometry3d(double dt_s)>;

// Linear irradiance times albedo (RGB, CV_32FC3, before exposure and noise).
cv::Mat RenderLinear(const Chimney& chimney, const RayTable& rays, const PoseAt& world_from_cam,
                     const ImageFormation& formation, const cv::Mat& vignetting_gain);
// The same into `out`, whose memory is reused where it has the image's size and type (a
// fresh 7 MB image costs its pages' first-touch faults and a zero fill: 6 % of the
// industrial chimney's pairs at 960x600 on 2 cores).
void RenderLinear(const Chimney& chimney, const RayTable& rays, const PoseAt& world_from_cam,
                  const ImageFormation& formation, const cv::Mat& vignetting_gain, cv::Mat* out);

// The 8-bit colour image the camera records (BGR, as OpenCV writes PNGs).
cv::Mat ToSensorImage(const cv::Mat& linear, const ImageFormation& formation,
                      std::uint64_t noise_key);
// The same into `out`, reused where it has the image's size and type.
void ToSensorImage(const cv::Mat& linear, const ImageFormation& formation, std::uint64_t noise_key,
                   cv::Mat* out);

}  // namespace flue::sim
