#pragma once

// Forster et al. 2015's robot-centric 2D elevation map: a square window of cells that
// follows the vehicle, each cell a Gaussian height (h, sigma2_h), updated by depth maps
// of the down camera.
//
// Measurement (sec. IV-B): a depth z along the pixel's unit-z ray r in the camera gives
// the world point p = R z r + t and the height h~ = p_z; its variance from the
// projection's Jacobian, sigma2~ = (R r)_z^2 sigma2_z + sigma_rot^2 ((R z r)_x^2 +
// (R z r)_y^2) + sigma_pos_z^2 (the depth's variance, an isotropic attitude error
// about the world axes, the position's vertical error). Update (eq. 6):
//   h <- (sigma2 h~ + sigma2~ h) / (sigma2 + sigma2~),  sigma2 <- sigma2 sigma2~ / (sigma2 +
//   sigma2~).
//
// Window: `cells` x `cells` cells of the current resolution, its cells on a grid fixed in
// the world (corners at integer multiples of the resolution). Move() shifts the window
// as ANYbotics grid_map does: the storage is a circular buffer; the rows and columns
// that leave are cleared and reused for those that enter, and no cell is copied.
// Resolution (sec. IV-C): s_opt = z * block_px / f (an 8 px block's footprint at
// height z); the resolution doubles when s_opt >= alpha_up * s and halves when
// s_opt <= s / alpha_down, each time resampling the window about its centre
// (a doubled cell is the inverse-variance mean of its four cells, a halved cell
// copies its parent).
//
// Grid convention of the copies handed out: io/elevation_grid.h.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "io/camera.h"
#include "io/elevation_grid.h"

namespace flue::recon {

struct ElevationMapOptions {
  int cells = 128;                  // window side in cells, [8, 4096]
  double resolution_m = 0.04;       // the starting cell size, > 0
  double min_resolution_m = 0.005;  // adaptation never goes finer than this
  double max_resolution_m = 0.64;   // nor coarser than this
  double alpha_up = 1.8;            // double when s_opt >= alpha_up * s, > 1
  double alpha_down = 1.8;          // halve when s_opt <= s / alpha_down, > 1
  int block_px = 8;                 // s_opt's block, px
  double rotation_sigma_rad = 0.0;  // attitude error in the Jacobian, >= 0
  double position_sigma_z_m = 0.0;  // vertical position error, >= 0
  double min_variance_m2 = 1e-8;    // floor on a measurement's variance, > 0

  std::string Check() const;  // empty when usable
};

struct ElevationUpdateSummary {
  int measurements = 0;  // depths offered
  int fused = 0;         // fell inside the window
  double seconds = 0;
};

class ElevationMap {
 public:
  // Centred on centre_xy. Throws flue::InputError when options.Check() fails.
  ElevationMap(const ElevationMapOptions& options, const Eigen::Vector2d& centre_xy);

  // Shifts the window to centre on centre_xy (snapped to the cell grid); the cells that
  // leave are cleared, the others keep their storage.
  void Move(const Eigen::Vector2d& centre_xy);
  // The rule of sec. IV-C for a camera at height_m above the ground with focal length
  // focal_px; true when the resolution changed.
  bool AdaptResolution(double height_m, double focal_px);
  // Resamples the window to a resolution of resolution_m * 2^k (k = +-1 in
  // AdaptResolution); other factors resample by the nearest parent cell.
  void SetResolution(double resolution_m);

  // One height measurement at world (x, y); false when outside the window.
  bool Fuse(const Eigen::Vector2d& xy, double height_m, double variance_m2);
  // Every finite depth of a depth image (CV_32F z, the camera's size) with its variance
  // (CV_32F, m^2), rays from `rays` (CV_32FC3 unit-z rays of every pixel, RayTable()).
  ElevationUpdateSummary Update(const cv::Mat& depth, const cv::Mat& sigma2, const cv::Mat& rays,
                                const Eigen::Isometry3d& world_from_cam);
  // The depths of a block depth map (reconstruction/depth_regularization.h's DepthMap:
  // depth, sigma2, pixel_x, pixel_y) seen by `camera`.
  ElevationUpdateSummary UpdateBlocks(const cv::Mat& depth, const cv::Mat& sigma2,
                                      const cv::Mat& pixel_x, const cv::Mat& pixel_y,
                                      const io::Camera& camera,
                                      const Eigen::Isometry3d& world_from_cam);

  double resolution_m() const { return resolution_m_; }
  int cells() const { return n_; }
  // The outer corner of the window's cell (0, 0) (minimum x and y).
  const Eigen::Vector2d& origin_m() const { return origin_m_; }
  Eigen::Vector2d Centre() const {
    return origin_m_ + Eigen::Vector2d::Constant(0.5 * n_ * resolution_m_);
  }
  // A copy of the window in io::ElevationGrid's order.
  io::ElevationGrid ToGrid() const;

 private:
  std::size_t Storage(int i, int j) const;  // window cell (i, j) -> storage index
  void ClearColumn(int storage_i);
  void ClearRow(int storage_j);

  ElevationMapOptions options_;
  int n_;
  double resolution_m_;
  Eigen::Vector2d origin_m_;
  int start_i_ = 0, start_j_ = 0;  // storage column / row of window cell (0, 0)
  std::vector<float> height_, variance_, observations_;
  // Update's per-frame sums in information form (precision, precision x
  // height, count), fused into the cells once at the end: the product of
  // Gaussians is associative, and the sums carry no dependency through a
  // division from one depth to the next.
  std::vector<float> frame_precision_, frame_weighted_, frame_count_;
  std::vector<std::size_t> frame_touched_;  // the cells whose sums are not zero
};

// Unit-z rays (CV_32FC3: x, y, 1) of every pixel of `camera`, for ElevationMap::Update.
cv::Mat RayTable(const io::Camera& camera);

}  // namespace flue::recon
