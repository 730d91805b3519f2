#include "simulation/floor_scene_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "simulation/noise.h"
#include "simulation/renderer.h"

namespace flue::sim {

namespace {
constexpr double kHoleDepthM = 1.0;  // the ash hopper's bottom below the floor, for the camera
}  // namespace

std::string FloorRenderOptions::Check() const {
  if (!(raster_m > 0.0005 && raster_m <= 0.05)) return "floor raster must be in (0.0005, 0.05] m";
  if (supersample < 1 || supersample > 8) return "supersampling must be in [1, 8]";
  return {};
}

FloorSceneRenderer::FloorSceneRenderer(const FloorScene& scene, const io::Camera& camera,
                                       const FloorRenderOptions& options)
    : scene_(scene), camera_(camera), options_(options) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  const double r = options.raster_m;
  n_ = static_cast<int>(std::ceil(scene.options().size_m / r)) + 1;
  origin_ = -scene.half_size_m();
  height_.resize(static_cast<std::size_t>(n_) * n_);
  material_.resize(height_.size());
  const double hole_z = scene.options().floor_z_m - kHoleDepthM;
  cv::parallel_for_(cv::Range(0, n_), [&](const cv::Range& rows) {
    for (int j = rows.start; j < rows.end; ++j) {
      for (int i = 0; i < n_; ++i) {
        const FloorSurface s = scene.SurfaceAt(origin_ + i * r, origin_ + j * r);
        const std::size_t k = static_cast<std::size_t>(j) * n_ + i;
        height_[k] = static_cast<float>(std::isfinite(s.height_m) ? s.height_m : hole_z);
        material_[k] = s.material;
      }
    }
  });
  // Each block's maximum over itself and its eight neighbours: a ray that moves at most one
  // block sideways from anywhere in a block stays above the surface while above that value.
  nb_ = (n_ + block_ - 1) / block_;
  std::vector<float> own(static_cast<std::size_t>(nb_) * nb_, -std::numeric_limits<float>::max());
  for (int j = 0; j < n_; ++j) {
    for (int i = 0; i < n_; ++i) {
      float& m = own[static_cast<std::size_t>(j / block_) * nb_ + i / block_];
      m = std::max(m, height_[static_cast<std::size_t>(j) * n_ + i]);
    }
  }
  block_max_ = own;
  for (int bj = 0; bj < nb_; ++bj) {
    for (int bi = 0; bi < nb_; ++bi) {
      float m = own[static_cast<std::size_t>(bj) * nb_ + bi];
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          const int u = bi + di, v = bj + dj;
          if (u >= 0 && v >= 0 && u < nb_ && v < nb_) {
            m = std::max(m, own[static_cast<std::size_t>(v) * nb_ + u]);
          }
        }
      }
      block_max_[static_cast<std::size_t>(bj) * nb_ + bi] = m + 1e-4f;
    }
  }
  const int w = camera.width(), h = camera.height();
  corner_rays_.resize(static_cast<std::size_t>(w + 1) * (h + 1));
  for (int v = 0; v <= h; ++v) {
    for (int u = 0; u <= w; ++u) {
      corner_rays_[static_cast<std::size_t>(v) * (w + 1) + u] =
          camera.Unproject(Eigen::Vector2d(u - 0.5, v - 0.5)).cast<float>();
    }
  }
}

double FloorSceneRenderer::RasterHeight(double x, double y) const {
  const double r = options_.raster_m;
  const double fx = std::clamp((x - origin_) / r, 0.0, n_ - 1.000001);
  const double fy = std::clamp((y - origin_) / r, 0.0, n_ - 1.000001);
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  const double a = fx - i, b = fy - j;
  const float* p = height_.data() + static_cast<std::size_t>(j) * n_ + i;
  return (1 - b) * ((1 - a) * p[0] + a * p[1]) + b * ((1 - a) * p[n_] + a * p[n_ + 1]);
}

double FloorSceneRenderer::CoarseMax(double x, double y) const {
  const double span = block_ * options_.raster_m;
  const int bi = std::clamp(static_cast<int>(std::floor((x - origin_) / span)), 0, nb_ - 1);
  const int bj = std::clamp(static_cast<int>(std::floor((y - origin_) / span)), 0, nb_ - 1);
  return block_max_[static_cast<std::size_t>(bj) * nb_ + bi];
}

std::optional<FloorHit> FloorSceneRenderer::Intersect(const Eigen::Vector3d& origin,
                                                      const Eigen::Vector3d& dir) const {
  const double length = dir.norm();
  if (!(length > 0)) return std::nullopt;
  const Eigen::Vector3d d = dir / length;
  const double half = scene_.half_size_m();
  const double side = std::hypot(d.x(), d.y());
  const double block_m = block_ * options_.raster_m, fine = 0.5 * options_.raster_m;
  double t = 0, t_above = 0;
  for (int iteration = 0; iteration < 100000; ++iteration) {
    const Eigen::Vector3d p = origin + t * d;
    if (std::abs(p.x()) > half || std::abs(p.y()) > half) return std::nullopt;
    const double top = CoarseMax(p.x(), p.y());
    if (p.z() > top) {
      // Above everything within a block sideways: go down to that height or one block across.
      const double down = d.z() < 0 ? (p.z() - top) / -d.z() : std::numeric_limits<double>::infinity();
      const double across = side > 1e-12 ? block_m / side : std::numeric_limits<double>::infinity();
      const double step = std::min(down, across);
      if (!std::isfinite(step)) return std::nullopt;
      t_above = t;
      t += std::max(step, 1e-6);
      continue;
    }
    if (p.z() > RasterHeight(p.x(), p.y())) {
      t_above = t;
      t += fine;
      continue;
    }
    // Bisection between the last point above and this one below.
    double lo = t_above, hi = t;
    for (int k = 0; k < 20; ++k) {
      const double mid = 0.5 * (lo + hi);
      const Eigen::Vector3d q = origin + mid * d;
      (q.z() > RasterHeight(q.x(), q.y()) ? lo : hi) = mid;
    }
    FloorHit hit;
    hit.point_in_world = origin + hi * d;
    const double x = hit.point_in_world.x(), y = hit.point_in_world.y(), e = options_.raster_m;
    const double gx = (RasterHeight(x + e, y) - RasterHeight(x - e, y)) / (2 * e);
    const double gy = (RasterHeight(x, y + e) - RasterHeight(x, y - e)) / (2 * e);
    hit.normal = Eigen::Vector3d(-gx, -gy, 1).normalized();
    hit.range_m = hi;
    const int i = std::clamp(static_cast<int>(std::lround((x - origin_) / e)), 0, n_ - 1);
    const int j = std::clamp(static_cast<int>(std::lround((y - origin_) / e)), 0, n_ - 1);
    hit.albedo = scene_.AlbedoAt(x, y, material_[static_cast<std::size_t>(j) * n_ + i]);
    return hit;
  }
  return std::nullopt;
}

cv::Mat FloorSceneRenderer::Render(const Eigen::Isometry3d& world_from_cam, bool noise,
                                   std::uint64_t noise_key) const {
  const int w = camera_.width(), h = camera_.height(), n = options_.supersample;
  const Eigen::Matrix3d rotation = world_from_cam.linear();
  const Eigen::Vector3d origin = world_from_cam.translation();
  const ImageFormation f;
  const double light = scene_.options().light;
  cv::Mat linear(h, w, CV_32FC3);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      auto* row = linear.ptr<cv::Vec3f>(v);
      for (int u = 0; u < w; ++u) {
        const auto at = [&](int du, int dv) -> Eigen::Vector3d {
          return corner_rays_[static_cast<std::size_t>(v + dv) * (w + 1) + u + du].cast<double>();
        };
        const Eigen::Vector3d r00 = at(0, 0), r10 = at(1, 0), r01 = at(0, 1), r11 = at(1, 1);
        double sum = 0;
        for (int j = 0; j < n; ++j) {
          const double b = (j + 0.5) / n;
          for (int i = 0; i < n; ++i) {
            const double a = (i + 0.5) / n;
            const Eigen::Vector3d ray =
                rotation * ((1 - b) * ((1 - a) * r00 + a * r10) + b * ((1 - a) * r01 + a * r11));
            const auto hit = Intersect(origin, ray);
            if (!hit) continue;
            const double cos = std::abs(hit->normal.dot(ray.normalized()));
            const double range2 = std::max(hit->range_m * hit->range_m, 1e-4);
            sum += hit->albedo * light * (f.led_power * cos / range2 + f.ambient);
          }
        }
        row[u] = cv::Vec3f::all(static_cast<float>(sum / (n * n)));
      }
    }
  });
  cv::GaussianBlur(linear, linear, cv::Size(0, 0), 0.6);  // the lens' blur, as FloorRenderer
  ImageFormation formation;
  formation.noise = noise;
  cv::Mat colour, grey;
  ToSensorImage(linear, formation, noise_key, &colour);
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

cv::Mat FloorSceneRenderer::RenderDepth(const Eigen::Isometry3d& world_from_cam) const {
  const int w = camera_.width(), h = camera_.height();
  cv::Mat depth(h, w, CV_32FC1);
  const Eigen::Matrix3d rotation = world_from_cam.linear();
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      auto* row = depth.ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        const Eigen::Vector3d ray = camera_.Unproject(Eigen::Vector2d(u, v));  // z = 1
        const auto hit = Intersect(world_from_cam.translation(), rotation * ray);
        row[u] = hit ? static_cast<float>(hit->range_m / ray.norm())
                     : std::numeric_limits<float>::quiet_NaN();
      }
    }
  });
  return depth;
}

}  // namespace flue::sim
