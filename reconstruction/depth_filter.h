#pragma once

// Monocular depth from one moving camera: a depth filter per seed of a reference
// frame, updated by every later frame (Vogiatzis & Hernandez 2011, as in REMODE,
// Pizzoli et al. 2014, and Forster et al. 2015's elevation mapping).
//
// A seed is one pixel of the reference frame: the pixel with the strongest image
// gradient in each block_px x block_px block (block_px = 1: every pixel). Its depth
// is z in the reference camera (along the optical axis, metres). Each seed holds
// the Gaussian x uniform inlier mixture's parameters: the depth's mean and variance
// (mu, sigma2) and the Beta distribution's a, b on the inlier ratio. An update
// searches the 95 % interval mu +- 2 sigma along the epipolar curve of the new
// frame (the lens model is applied to every sample, so distortion bends the curve)
// with a 5x5 zero-mean NCC of the reference patch warped by the local affine map
// at depth mu, refines the best score to a sub-sample by a parabola, and fuses the
// triangulated depth with the one-pixel error tau from the law of sines.
// A seed converges when its inlier probability a / (a + b) exceeds eta and
// sigma2 < (sigma_threshold * mu)^2; a seed whose inlier probability falls under
// eta_outlier is dropped.
//
// Poses are world_from_cam (camera frame: z along the optical axis, io/camera.h).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "io/camera.h"

namespace flue::recon {

struct DepthFilterOptions {
  int block_px = 8;                 // one seed per block; 1 = every pixel. [1, 64]
  double min_depth_m = 0.3;         // the prior's depth range (the uniform outlier's support)
  double max_depth_m = 8.0;         // > min_depth_m
  double min_gradient = 3.0;        // grey levels per pixel: weaker blocks get no seed
  double min_zmncc = 0.8;           // a match scores at least this, (0, 1)
  double eta = 0.7;                 // converged: inlier probability above this, (0, 1)
  double eta_outlier = 0.1;         // dropped: inlier probability under this, [0, eta)
  double sigma_threshold = 0.01;    // converged: sigma < this x depth (relative), > 0
  double beta_a = 10, beta_b = 10;  // the Beta prior on the inlier ratio, > 0
  int max_search_px = 400;          // longest epipolar search, pixels (the curve is cut)
  double min_parallax_deg = 0.5;    // a frame closer to the reference than this is not used

  std::string Check() const;  // empty when usable
};

struct DepthSeed {
  Eigen::Vector2d pixel;         // in the reference image (io/camera.h's convention)
  int block_x = 0, block_y = 0;  // its block: pixel / block_px
  Eigen::Vector3d ray;           // unit-z ray of the pixel (z = 1)
  double mu = 0;                 // mean depth, m
  double sigma2 = 0;             // depth variance, m^2
  double a = 10, b = 10;         // Beta distribution on the inlier ratio
  int updates = 0;               // measurements fused (inliers and outliers)
  bool converged = false;
  bool dropped = false;
  double InlierProbability() const { return a / (a + b); }
};

struct DepthUpdateSummary {
  int seeds = 0;      // live seeds before the update
  int searched = 0;   // seeds whose interval projected into the image
  int matched = 0;    // a match above min_zmncc
  int converged = 0;  // after the update
  int dropped = 0;    // after the update (cumulative)
  bool used = false;  // false when the frame had too little parallax
  double seconds = 0;
};

class DepthFilter {
 public:
  // Throws flue::InputError when options.Check() fails.
  DepthFilter(const io::Camera& camera, const DepthFilterOptions& options);

  // Starts a new reference frame (8-bit grey, the camera's size): seeds on the
  // blocks with enough gradient, each at the prior's mean depth `depth_guess_m`
  // with the range's variance (REMODE's initialisation).
  // Throws flue::InputError for an image of another size or type.
  void SetReference(const cv::Mat& image, const Eigen::Isometry3d& world_from_cam,
                    double depth_guess_m);
  // Updates every live, unconverged seed with a new frame.
  DepthUpdateSummary Update(const cv::Mat& image, const Eigen::Isometry3d& world_from_cam);

  const std::vector<DepthSeed>& seeds() const { return seeds_; }
  const Eigen::Isometry3d& world_from_reference() const { return world_from_ref_; }
  const io::Camera& camera() const { return camera_; }
  // The grid of blocks: seeds' block_x < BlocksX(), block_y < BlocksY().
  int BlocksX() const { return camera_.width() / options_.block_px; }
  int BlocksY() const { return camera_.height() / options_.block_px; }
  const DepthFilterOptions& options() const { return options_; }
  int ConvergedCount() const;
  int LiveCount() const;  // not dropped

 private:
  bool UpdateSeed(DepthSeed& seed, const cv::Mat& image, const Eigen::Isometry3d& cur_from_ref,
                  double* matched) const;

  io::Camera camera_;
  DepthFilterOptions options_;
  cv::Mat reference_;  // CV_32F
  Eigen::Isometry3d world_from_ref_ = Eigen::Isometry3d::Identity();
  std::vector<DepthSeed> seeds_;
  double pixel_error_angle_ = 0;  // one pixel's angle at the image centre, rad
};

// Forster 2015 / REMODE's Vogiatzis-Hernandez update of one seed with a depth
// measurement x of standard deviation tau (exposed for tests).
void FuseDepthMeasurement(double x, double tau2, double depth_range_m, DepthSeed& seed);

// The one-pixel depth error tau (law of sines, REMODE eq. (7)): the change of the
// depth z along `ray` (unit-z, reference camera) when the angle at the new camera
// grows by `pixel_angle_rad`. ref_to_cur_centre is the new camera's centre in the
// reference frame.
double OnePixelDepthError(const Eigen::Vector3d& ray, double z,
                          const Eigen::Vector3d& ref_to_cur_centre, double pixel_angle_rad);

}  // namespace flue::recon
