#include "reconstruction/elevation_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "io/error.h"

namespace flue::recon {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Forster 2015, eq. (6): the product of the cell's and the measurement's Gaussians.
// `measurements`: how many the Gaussian (h, var) stands for.
inline void FuseCell(float h, float var, float& cell_h, float& cell_var, float& count,
                     float measurements = 1) {
  if (count == 0) {
    cell_h = h;
    cell_var = var;
  } else {
    const float inv = 1.0f / (cell_var + var);
    cell_h = (cell_var * h + var * cell_h) * inv;
    cell_var = cell_var * var * inv;
  }
  count += measurements;
}

}  // namespace

std::string ElevationMapOptions::Check() const {
  if (cells < 8 || cells > 4096) return "elevation map must be 8 to 4096 cells on a side";
  if (!(resolution_m > 0)) return "elevation map resolution must be positive";
  if (!(min_resolution_m > 0 && max_resolution_m >= min_resolution_m))
    return "elevation map resolution bounds must satisfy 0 < min <= max";
  if (!(alpha_up > 1 && alpha_down > 1)) return "alpha_up and alpha_down must exceed 1";
  if (block_px < 1) return "the resolution's block must be at least 1 px";
  if (!(rotation_sigma_rad >= 0 && position_sigma_z_m >= 0))
    return "pose errors must not be negative";
  if (!(min_variance_m2 > 0)) return "minimum variance must be positive";
  return {};
}

ElevationMap::ElevationMap(const ElevationMapOptions& options, const Eigen::Vector2d& centre_xy)
    : options_(options), n_(options.cells), resolution_m_(options.resolution_m) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  const auto size = static_cast<std::size_t>(n_) * n_;
  height_.assign(size, kNaN);
  variance_.assign(size, kNaN);
  observations_.assign(size, 0);
  origin_m_ = ((centre_xy.array() / resolution_m_ - 0.5 * n_).round() * resolution_m_).matrix();
}

std::size_t ElevationMap::Storage(int i, int j) const {
  const int si = (start_i_ + i) % n_, sj = (start_j_ + j) % n_;
  return static_cast<std::size_t>(sj) * n_ + si;
}

void ElevationMap::ClearColumn(int si) {
  for (int sj = 0; sj < n_; ++sj) {
    const std::size_t k = static_cast<std::size_t>(sj) * n_ + si;
    height_[k] = variance_[k] = kNaN;
    observations_[k] = 0;
  }
}

void ElevationMap::ClearRow(int sj) {
  const std::size_t row = static_cast<std::size_t>(sj) * n_;
  std::fill_n(height_.begin() + static_cast<std::ptrdiff_t>(row), n_, kNaN);
  std::fill_n(variance_.begin() + static_cast<std::ptrdiff_t>(row), n_, kNaN);
  std::fill_n(observations_.begin() + static_cast<std::ptrdiff_t>(row), n_, 0.0f);
}

void ElevationMap::Move(const Eigen::Vector2d& centre_xy) {
  const Eigen::Vector2d origin =
      ((centre_xy.array() / resolution_m_ - 0.5 * n_).round() * resolution_m_).matrix();
  const auto di = static_cast<int>(std::lround((origin.x() - origin_m_.x()) / resolution_m_));
  const auto dj = static_cast<int>(std::lround((origin.y() - origin_m_.y()) / resolution_m_));
  origin_m_ = origin;
  if (di == 0 && dj == 0) return;
  if (std::abs(di) >= n_ || std::abs(dj) >= n_) {
    std::fill(height_.begin(), height_.end(), kNaN);
    std::fill(variance_.begin(), variance_.end(), kNaN);
    std::fill(observations_.begin(), observations_.end(), 0.0f);
    start_i_ = start_j_ = 0;
    return;
  }
  // Moving by +d: the window's first d columns leave and their storage becomes the last
  // d; by -d: the last d leave and become the first (grid_map's GridMap::move).
  for (int k = 0; k < std::abs(di); ++k) ClearColumn((start_i_ + (di > 0 ? k : n_ + di + k)) % n_);
  for (int k = 0; k < std::abs(dj); ++k) ClearRow((start_j_ + (dj > 0 ? k : n_ + dj + k)) % n_);
  start_i_ = ((start_i_ + di) % n_ + n_) % n_;
  start_j_ = ((start_j_ + dj) % n_ + n_) % n_;
}

void ElevationMap::SetResolution(double resolution_m) {
  if (!(resolution_m > 0)) throw InputError("elevation map resolution must be positive");
  const Eigen::Vector2d centre = Centre();
  const Eigen::Vector2d origin =
      ((centre.array() / resolution_m - 0.5 * n_).round() * resolution_m).matrix();
  const auto size = static_cast<std::size_t>(n_) * n_;
  std::vector<float> h(size, kNaN), var(size, kNaN), obs(size, 0);
  const auto cell_of = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2i(static_cast<int>(std::floor((p.x() - origin.x()) / resolution_m)),
                           static_cast<int>(std::floor((p.y() - origin.y()) / resolution_m)));
  };
  if (resolution_m > resolution_m_) {
    // Coarser: the inverse-variance mean of the cells whose centres fall in a new cell; its
    // variance their harmonic mean (neighbouring cells are not independent views of it).
    std::vector<double> sum_w(size, 0), sum_wh(size, 0);
    std::vector<float> measurements(size, 0);
    for (int j = 0; j < n_; ++j) {
      for (int i = 0; i < n_; ++i) {
        const std::size_t k = Storage(i, j);
        if (observations_[k] == 0) continue;
        const Eigen::Vector2i c =
            cell_of(origin_m_ + resolution_m_ * Eigen::Vector2d(i + 0.5, j + 0.5));
        if (c.x() < 0 || c.y() < 0 || c.x() >= n_ || c.y() >= n_) continue;
        const auto t = static_cast<std::size_t>(c.y()) * n_ + c.x();
        const double w = 1.0 / std::max(static_cast<double>(variance_[k]), 1e-12);
        sum_w[t] += w;
        sum_wh[t] += w * height_[k];
        obs[t] += 1;  // cells here, measurements below
        measurements[t] += observations_[k];
      }
    }
    for (std::size_t t = 0; t < size; ++t) {
      if (obs[t] == 0) continue;
      h[t] = static_cast<float>(sum_wh[t] / sum_w[t]);
      var[t] = static_cast<float>(obs[t] / sum_w[t]);
      obs[t] = measurements[t];
    }
  } else {
    // Finer: each new cell copies the old cell under its centre.
    for (int j = 0; j < n_; ++j) {
      for (int i = 0; i < n_; ++i) {
        const Eigen::Vector2d p = origin + resolution_m * Eigen::Vector2d(i + 0.5, j + 0.5);
        const auto oi = static_cast<int>(std::floor((p.x() - origin_m_.x()) / resolution_m_));
        const auto oj = static_cast<int>(std::floor((p.y() - origin_m_.y()) / resolution_m_));
        if (oi < 0 || oj < 0 || oi >= n_ || oj >= n_) continue;
        const std::size_t k = Storage(oi, oj), t = static_cast<std::size_t>(j) * n_ + i;
        h[t] = height_[k];
        var[t] = variance_[k];
        obs[t] = observations_[k];
      }
    }
  }
  height_.swap(h);
  variance_.swap(var);
  observations_.swap(obs);
  start_i_ = start_j_ = 0;
  origin_m_ = origin;
  resolution_m_ = resolution_m;
}

bool ElevationMap::AdaptResolution(double height_m, double focal_px) {
  if (!(height_m > 0 && focal_px > 0)) return false;
  const double s_opt = height_m * options_.block_px / focal_px;  // Forster 2015, sec. IV-C
  double s = resolution_m_;
  while (s_opt >= options_.alpha_up * s && 2 * s <= options_.max_resolution_m * (1 + 1e-9)) s *= 2;
  while (s_opt <= s / options_.alpha_down && s / 2 >= options_.min_resolution_m * (1 - 1e-9))
    s /= 2;
  if (s == resolution_m_) return false;
  SetResolution(s);
  return true;
}

bool ElevationMap::Fuse(const Eigen::Vector2d& xy, double height_m, double variance_m2) {
  const auto i = static_cast<int>(std::floor((xy.x() - origin_m_.x()) / resolution_m_));
  const auto j = static_cast<int>(std::floor((xy.y() - origin_m_.y()) / resolution_m_));
  if (i < 0 || j < 0 || i >= n_ || j >= n_ || !std::isfinite(height_m)) return false;
  const std::size_t k = Storage(i, j);
  FuseCell(static_cast<float>(height_m),
           static_cast<float>(std::max(variance_m2, options_.min_variance_m2)), height_[k],
           variance_[k], observations_[k]);
  return true;
}

ElevationUpdateSummary ElevationMap::Update(const cv::Mat& depth, const cv::Mat& sigma2,
                                            const cv::Mat& rays,
                                            const Eigen::Isometry3d& world_from_cam) {
  const auto start = std::chrono::steady_clock::now();
  if (depth.type() != CV_32F || sigma2.type() != CV_32F || rays.type() != CV_32FC3 ||
      depth.size() != sigma2.size() || depth.size() != rays.size())
    throw InputError(
        "elevation update: depth and variance must be CV_32F and rays CV_32FC3, "
        "all of one size");
  ElevationUpdateSummary summary;
  const Eigen::Matrix3f r = world_from_cam.linear().cast<float>();
  const Eigen::Vector3f t = world_from_cam.translation().cast<float>();
  const auto inv_s = static_cast<float>(1.0 / resolution_m_);
  const auto ox = static_cast<float>(origin_m_.x()), oy = static_cast<float>(origin_m_.y());
  const auto rot2 = static_cast<float>(options_.rotation_sigma_rad * options_.rotation_sigma_rad);
  const auto pos2 = static_cast<float>(options_.position_sigma_z_m * options_.position_sigma_z_m);
  const auto min_var = static_cast<float>(options_.min_variance_m2);
  const bool pose_terms = rot2 > 0 || pos2 > 0;
  // Cell indices by truncation of a shifted value (cheaper than floor in this loop): exact to
  // 2^-11 cells; values below -kShift still land below 0 and are rejected.
  constexpr float kShift = 4096;
  if (frame_count_.size() != height_.size()) {
    frame_precision_.assign(height_.size(), 0);
    frame_weighted_.assign(height_.size(), 0);
    frame_count_.assign(height_.size(), 0);
  }
  for (int v = 0; v < depth.rows; ++v) {
    const float* z_row = depth.ptr<float>(v);
    const float* s_row = sigma2.ptr<float>(v);
    const auto* ray_row = rays.ptr<cv::Vec3f>(v);
    for (int u = 0; u < depth.cols; ++u) {
      const float z = z_row[u];
      if (!(z > 0)) continue;  // NaN too
      ++summary.measurements;
      const float rx = ray_row[u][0], ry = ray_row[u][1];
      const float dx = r(0, 0) * rx + r(0, 1) * ry + r(0, 2);
      const float dy = r(1, 0) * rx + r(1, 1) * ry + r(1, 2);
      const float dz = r(2, 0) * rx + r(2, 1) * ry + r(2, 2);
      const float px = z * dx + t.x(), py = z * dy + t.y(), pz = z * dz + t.z();
      const int i = static_cast<int>((px - ox) * inv_s + kShift) - static_cast<int>(kShift);
      const int j = static_cast<int>((py - oy) * inv_s + kShift) - static_cast<int>(kShift);
      if (static_cast<unsigned>(i) >= static_cast<unsigned>(n_) ||
          static_cast<unsigned>(j) >= static_cast<unsigned>(n_))
        continue;
      // The Jacobian of p_z: d p_z / d z = d_z; attitude: (z d)_x, (z d)_y; position: 1.
      float var = dz * dz * s_row[u];
      if (pose_terms) var += rot2 * z * z * (dx * dx + dy * dy) + pos2;
      var = std::max(var, min_var);
      int si = start_i_ + i, sj = start_j_ + j;
      if (si >= n_) si -= n_;
      if (sj >= n_) sj -= n_;
      const std::size_t k = static_cast<std::size_t>(sj) * n_ + si;
      const float w = 1.0f / var;
      if (frame_count_[k] == 0) frame_touched_.push_back(k);
      frame_precision_[k] += w;
      frame_weighted_[k] += w * pz;
      frame_count_[k] += 1;
      ++summary.fused;
    }
  }
  // The frame's measurements of each cell as one Gaussian, fused with the cell.
  for (const std::size_t k : frame_touched_) {
    const float var = 1.0f / frame_precision_[k];
    FuseCell(frame_weighted_[k] * var, var, height_[k], variance_[k], observations_[k],
             frame_count_[k]);
    frame_precision_[k] = frame_weighted_[k] = frame_count_[k] = 0;
  }
  frame_touched_.clear();
  summary.seconds = Seconds(start);
  return summary;
}

ElevationUpdateSummary ElevationMap::UpdateBlocks(const cv::Mat& depth, const cv::Mat& sigma2,
                                                  const cv::Mat& pixel_x, const cv::Mat& pixel_y,
                                                  const io::Camera& camera,
                                                  const Eigen::Isometry3d& world_from_cam) {
  const auto start = std::chrono::steady_clock::now();
  ElevationUpdateSummary summary;
  const Eigen::Matrix3d r = world_from_cam.linear();
  const double rot2 = options_.rotation_sigma_rad * options_.rotation_sigma_rad;
  const double pos2 = options_.position_sigma_z_m * options_.position_sigma_z_m;
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const float z = depth.at<float>(y, x);
      if (!(z > 0)) continue;
      ++summary.measurements;
      const Eigen::Vector3d d =
          r * camera.Unproject(Eigen::Vector2d(pixel_x.at<float>(y, x), pixel_y.at<float>(y, x)));
      const Eigen::Vector3d p = world_from_cam.translation() + z * d;
      const double var =
          d.z() * d.z() * sigma2.at<float>(y, x) + rot2 * z * z * d.head<2>().squaredNorm() + pos2;
      if (Fuse(p.head<2>(), p.z(), var)) ++summary.fused;
    }
  }
  summary.seconds = Seconds(start);
  return summary;
}

io::ElevationGrid ElevationMap::ToGrid() const {
  io::ElevationGrid grid = io::ElevationGrid::Unmeasured(n_, n_, resolution_m_, origin_m_);
  for (int j = 0; j < n_; ++j) {
    for (int i = 0; i < n_; ++i) {
      const std::size_t k = Storage(i, j), t = grid.Index(i, j);
      if (observations_[k] == 0) continue;
      grid.height_m[t] = height_[k];
      grid.variance_m2[t] = variance_[k];
      grid.observations[t] = observations_[k];
    }
  }
  return grid;
}

cv::Mat RayTable(const io::Camera& camera) {
  cv::Mat rays(camera.height(), camera.width(), CV_32FC3);
  for (int v = 0; v < camera.height(); ++v) {
    auto* row = rays.ptr<cv::Vec3f>(v);
    for (int u = 0; u < camera.width(); ++u) {
      const Eigen::Vector3d r = camera.Unproject(Eigen::Vector2d(u, v));
      row[u] = cv::Vec3f(static_cast<float>(r.x()), static_cast<float>(r.y()), 1.0f);
    }
  }
  return rays;
}

}  // namespace flue::recon
