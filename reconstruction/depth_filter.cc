#include "reconstruction/depth_filter.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <mutex>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"

namespace flue::recon {

namespace {

constexpr int kHalf = 2;  // 5x5 patches
constexpr int kPatch = (2 * kHalf + 1) * (2 * kHalf + 1);
constexpr int kMargin = kHalf + 2;  // bilinear reads one pixel beyond the patch

using Patch = std::array<float, kPatch>;

float Bilinear(const cv::Mat& image, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const auto fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* r0 = image.ptr<float>(y0) + x0;
  const float* r1 = image.ptr<float>(y0 + 1) + x0;
  return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

bool Inside(const cv::Mat& image, const Eigen::Vector2d& p, double margin) {
  return p.x() >= margin && p.y() >= margin && p.x() < image.cols - 1 - margin &&
         p.y() < image.rows - 1 - margin;
}

// Zero mean, unit norm; false for a flat patch.
bool Normalise(Patch& p) {
  float mean = 0;
  for (const float v : p) mean += v;
  mean /= kPatch;
  float norm = 0;
  for (float& v : p) {
    v -= mean;
    norm += v * v;
  }
  if (norm < 1e-6f) return false;
  const float inv = 1.0f / std::sqrt(norm);
  for (float& v : p) v *= inv;
  return true;
}

// The current image's 5x5 patch at a sub-pixel centre: every pixel shares the
// centre's bilinear weights.
bool CurrentPatch(const cv::Mat& image, const Eigen::Vector2d& c, Patch& out) {
  const int x0 = static_cast<int>(std::floor(c.x())) - kHalf;
  const int y0 = static_cast<int>(std::floor(c.y())) - kHalf;
  const auto fx = static_cast<float>(c.x() - std::floor(c.x()));
  const auto fy = static_cast<float>(c.y() - std::floor(c.y()));
  const float w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
  int k = 0;
  for (int dy = 0; dy <= 2 * kHalf; ++dy) {
    const float* r0 = image.ptr<float>(y0 + dy) + x0;
    const float* r1 = image.ptr<float>(y0 + dy + 1) + x0;
    for (int dx = 0; dx <= 2 * kHalf; ++dx) {
      out[k++] = w00 * r0[dx] + w10 * r0[dx + 1] + w01 * r1[dx] + w11 * r1[dx + 1];
    }
  }
  return Normalise(out);
}

float Zmncc(const Patch& a, const Patch& b) {
  float s = 0;
  for (int k = 0; k < kPatch; ++k) s += a[k] * b[k];
  return s;
}

double GaussianPdf(double x, double mu, double sigma) {
  const double d = (x - mu) / sigma;
  return std::exp(-0.5 * d * d) / (sigma * std::sqrt(2 * M_PI));
}

}  // namespace

std::string DepthFilterOptions::Check() const {
  if (block_px < 1 || block_px > 64) return "depth filter block must be 1 to 64 px";
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m))
    return "depth range must satisfy 0 < min_depth_m < max_depth_m";
  if (!(min_gradient >= 0)) return "minimum gradient must not be negative";
  if (!(min_zmncc > 0 && min_zmncc < 1)) return "minimum ZMNCC must be in (0, 1)";
  if (!(eta > 0 && eta < 1)) return "eta (inlier probability to converge) must be in (0, 1)";
  if (!(eta_outlier >= 0 && eta_outlier < eta)) return "eta_outlier must be in [0, eta)";
  if (!(sigma_threshold > 0)) return "sigma threshold must be positive";
  if (!(beta_a > 0 && beta_b > 0)) return "the Beta prior's a and b must be positive";
  if (max_search_px < 4) return "the epipolar search must reach at least 4 px";
  if (!(min_parallax_deg >= 0)) return "minimum parallax must not be negative";
  return {};
}

// Vogiatzis & Hernandez 2011, eqs. (19)-(26) as in REMODE: the posterior of the
// Gaussian x uniform mixture approximated by a Gaussian x Beta by moment matching.
void FuseDepthMeasurement(double x, double tau2, double depth_range_m, DepthSeed& s) {
  const double norm_scale = std::sqrt(s.sigma2 + tau2);
  const double s2 = 1.0 / (1.0 / s.sigma2 + 1.0 / tau2);
  const double m = s2 * (s.mu / s.sigma2 + x / tau2);
  double c1 = s.a / (s.a + s.b) * GaussianPdf(x, s.mu, norm_scale);
  double c2 = s.b / (s.a + s.b) / depth_range_m;
  const double norm = c1 + c2;
  if (!(norm > 0)) return;
  c1 /= norm;
  c2 /= norm;
  const double ab = s.a + s.b;
  const double f = c1 * (s.a + 1) / (ab + 1) + c2 * s.a / (ab + 1);
  const double e = c1 * (s.a + 1) * (s.a + 2) / ((ab + 1) * (ab + 2)) +
                   c2 * s.a * (s.a + 1) / ((ab + 1) * (ab + 2));
  const double mu_new = c1 * m + c2 * s.mu;
  s.sigma2 = std::max(c1 * (s2 + m * m) + c2 * (s.sigma2 + s.mu * s.mu) - mu_new * mu_new, 1e-12);
  s.mu = mu_new;
  s.a = (e - f) / (f - e / f);
  s.b = s.a * (1 - f) / f;
  ++s.updates;
}

double OnePixelDepthError(const Eigen::Vector3d& ray, double z, const Eigen::Vector3d& t,
                          double pixel_angle_rad) {
  const double ray_norm = ray.norm();
  const Eigen::Vector3d f = ray / ray_norm;
  const double d = z * ray_norm;  // distance along the ray
  const double t_norm = t.norm();
  const Eigen::Vector3d a = f * d - t;
  const double a_norm = a.norm();
  const double alpha = std::acos(std::clamp(f.dot(t) / t_norm, -1.0, 1.0));
  const double beta = std::acos(std::clamp(a.dot(-t) / (t_norm * a_norm), -1.0, 1.0));
  const double beta_plus = beta + pixel_angle_rad;
  const double gamma_plus = M_PI - alpha - beta_plus;
  if (!(gamma_plus > 1e-9)) return d;  // no parallax: one pixel spans any depth
  const double d_plus = t_norm * std::sin(beta_plus) / std::sin(gamma_plus);
  return std::abs(d_plus - d) / ray_norm;
}

DepthFilter::DepthFilter(const io::Camera& camera, const DepthFilterOptions& options)
    : camera_(camera), options_(options) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  pixel_error_angle_ = 2.0 * std::atan(1.0 / (2.0 * camera.intrinsics().fx));
}

void DepthFilter::SetReference(const cv::Mat& image, const Eigen::Isometry3d& world_from_cam,
                               double depth_guess_m) {
  if (image.type() != CV_8UC1 || image.cols != camera_.width() || image.rows != camera_.height())
    throw InputError("depth filter: reference image must be 8-bit grey " +
                     std::to_string(camera_.width()) + "x" + std::to_string(camera_.height()));
  image.convertTo(reference_, CV_32F);
  world_from_ref_ = world_from_cam;
  seeds_.clear();
  cv::Mat gx, gy;
  cv::Sobel(reference_, gx, CV_32F, 1, 0, 3, 0.125);
  cv::Sobel(reference_, gy, CV_32F, 0, 1, 3, 0.125);
  const double range = options_.max_depth_m - options_.min_depth_m;
  const double guess = std::clamp(depth_guess_m, options_.min_depth_m, options_.max_depth_m);
  const int b = options_.block_px;
  for (int by = 0; by + b <= image.rows; by += b) {
    for (int bx = 0; bx + b <= image.cols; bx += b) {
      float best = -1;
      Eigen::Vector2d pixel;
      for (int y = std::max(by, kMargin); y < std::min(by + b, image.rows - kMargin); ++y) {
        for (int x = std::max(bx, kMargin); x < std::min(bx + b, image.cols - kMargin); ++x) {
          const float g = std::hypot(gx.at<float>(y, x), gy.at<float>(y, x));
          if (g > best) {
            best = g;
            pixel = Eigen::Vector2d(x, y);
          }
        }
      }
      if (best < options_.min_gradient) continue;
      DepthSeed& s = seeds_.emplace_back();
      s.pixel = pixel;
      s.block_x = bx / b;
      s.block_y = by / b;
      s.ray = camera_.Unproject(pixel);
      s.mu = guess;
      s.sigma2 = range * range / 36.0;  // REMODE's initial variance
      s.a = options_.beta_a;
      s.b = options_.beta_b;
    }
  }
}

bool DepthFilter::UpdateSeed(DepthSeed& s, const cv::Mat& image,
                             const Eigen::Isometry3d& cur_from_ref, double* score) const {
  const double sigma = std::sqrt(s.sigma2);
  const double z_near = std::max(options_.min_depth_m, s.mu - 2 * sigma);
  const double z_far = std::min(options_.max_depth_m, s.mu + 2 * sigma);
  const Eigen::Matrix3d r = cur_from_ref.linear();
  const Eigen::Vector3d t = cur_from_ref.translation();
  // The projected point is a projective-linear function of the inverse depth w:
  // samples even in w are near even along the curve.
  const auto at = [&](double w) { return camera_.Project(r * s.ray + t * w); };
  const auto near = at(1 / z_near), far = at(1 / z_far);
  if (!near || !far) return false;
  const double length = (*near - *far).norm();
  const double step_px = 0.7;
  const int n = std::clamp(static_cast<int>(std::ceil(length / step_px)) + 1, 3,
                           static_cast<int>(options_.max_search_px / step_px));
  // The reference patch as the current camera sees it: the affine map of the plane
  // z = mu (fronto-parallel in the reference) near the pixel.
  const Eigen::Vector3d p = s.ray * s.mu;
  const auto c0 = camera_.Project(cur_from_ref * p);
  const auto cx =
      camera_.Project(cur_from_ref * (camera_.Unproject(s.pixel + Eigen::Vector2d(1, 0)) * s.mu));
  const auto cy =
      camera_.Project(cur_from_ref * (camera_.Unproject(s.pixel + Eigen::Vector2d(0, 1)) * s.mu));
  if (!c0 || !cx || !cy) return false;
  Eigen::Matrix2d cur_from_ref_px;
  cur_from_ref_px << *cx - *c0, *cy - *c0;
  if (std::abs(cur_from_ref_px.determinant()) < 1e-3) return false;
  const Eigen::Matrix2d ref_from_cur_px = cur_from_ref_px.inverse();
  Patch ref;
  int k = 0;
  for (int dy = -kHalf; dy <= kHalf; ++dy) {
    for (int dx = -kHalf; dx <= kHalf; ++dx) {
      const Eigen::Vector2d q = s.pixel + ref_from_cur_px * Eigen::Vector2d(dx, dy);
      if (!Inside(reference_, q, 0)) return false;
      ref[k++] = Bilinear(reference_, q.x(), q.y());
    }
  }
  if (!Normalise(ref)) return false;
  const double w_near = 1 / z_near, w_far = 1 / z_far;
  std::vector<float> scores(static_cast<std::size_t>(n), -2.0f);
  int best = -1;
  Patch cur;
  bool any = false;
  for (int i = 0; i < n; ++i) {
    const double w = w_far + (w_near - w_far) * i / (n - 1);
    const auto c = at(w);
    if (!c || !Inside(image, *c, kHalf + 1)) continue;
    any = true;
    if (!CurrentPatch(image, *c, cur)) continue;
    scores[static_cast<std::size_t>(i)] = Zmncc(ref, cur);
    if (best < 0 || scores[static_cast<std::size_t>(i)] > scores[static_cast<std::size_t>(best)])
      best = i;
  }
  if (!any) return false;
  *score = best < 0 ? -1.0 : scores[static_cast<std::size_t>(best)];
  const double range = options_.max_depth_m - options_.min_depth_m;
  if (best < 0 || *score < options_.min_zmncc) {
    s.b += 1;  // no match: one more outlier (REMODE, SVO)
    ++s.updates;
    return true;
  }
  // Sub-sample: the parabola through the best score and its neighbours.
  double offset = 0;
  if (best > 0 && best + 1 < n && scores[static_cast<std::size_t>(best - 1)] > -2 &&
      scores[static_cast<std::size_t>(best + 1)] > -2) {
    const double l = scores[static_cast<std::size_t>(best - 1)];
    const double c = scores[static_cast<std::size_t>(best)];
    const double rr = scores[static_cast<std::size_t>(best + 1)];
    const double den = l - 2 * c + rr;
    if (den < 0) offset = std::clamp(0.5 * (l - rr) / den, -0.5, 0.5);
  }
  const double w = w_far + (w_near - w_far) * (best + offset) / (n - 1);
  const double z = 1 / w;
  const Eigen::Vector3d cur_centre_in_ref = -(r.transpose() * t);
  const double tau = OnePixelDepthError(s.ray, z, cur_centre_in_ref, pixel_error_angle_);
  FuseDepthMeasurement(z, tau * tau, range, s);
  return true;
}

DepthUpdateSummary DepthFilter::Update(const cv::Mat& image,
                                       const Eigen::Isometry3d& world_from_cam) {
  const auto start = std::chrono::steady_clock::now();
  if (image.type() != CV_8UC1 || image.cols != camera_.width() || image.rows != camera_.height())
    throw InputError("depth filter: image must be 8-bit grey " + std::to_string(camera_.width()) +
                     "x" + std::to_string(camera_.height()));
  if (reference_.empty()) throw InputError("depth filter: Update before SetReference");
  DepthUpdateSummary summary;
  const Eigen::Isometry3d cur_from_ref = world_from_cam.inverse() * world_from_ref_;
  // Parallax at the seeds' median depth.
  std::vector<double> depths;
  for (const DepthSeed& s : seeds_) {
    if (s.dropped) continue;
    ++summary.seeds;
    depths.push_back(s.mu);
  }
  if (!depths.empty()) {
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
    const double parallax =
        std::atan2(cur_from_ref.translation().norm(), depths[depths.size() / 2]);
    summary.used = parallax * 180 / M_PI >= options_.min_parallax_deg;
  }
  if (summary.used) {
    cv::Mat cur;
    image.convertTo(cur, CV_32F);
    std::mutex mutex;
    cv::parallel_for_(cv::Range(0, static_cast<int>(seeds_.size())), [&](const cv::Range& range) {
      int searched = 0, matched = 0;
      for (int i = range.start; i < range.end; ++i) {
        DepthSeed& s = seeds_[static_cast<std::size_t>(i)];
        if (s.dropped || s.converged) continue;
        double score = -1;
        if (!UpdateSeed(s, cur, cur_from_ref, &score)) continue;
        ++searched;
        if (score >= options_.min_zmncc) ++matched;
        const double p = s.InlierProbability();
        if (p < options_.eta_outlier) {
          s.dropped = true;
        } else if (p > options_.eta && s.sigma2 < std::pow(options_.sigma_threshold * s.mu, 2)) {
          s.converged = true;
        }
      }
      const std::lock_guard<std::mutex> lock(mutex);
      summary.searched += searched;
      summary.matched += matched;
    });
  }
  summary.converged = ConvergedCount();
  summary.dropped = static_cast<int>(seeds_.size()) - LiveCount();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

int DepthFilter::ConvergedCount() const {
  return static_cast<int>(std::count_if(
      seeds_.begin(), seeds_.end(), [](const DepthSeed& s) { return s.converged && !s.dropped; }));
}

int DepthFilter::LiveCount() const {
  return static_cast<int>(
      std::count_if(seeds_.begin(), seeds_.end(), [](const DepthSeed& s) { return !s.dropped; }));
}

}  // namespace flue::recon
