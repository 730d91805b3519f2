#include "simulation/renderer.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

#include "simulation/noise.h"

namespace flue::sim {

double Vignetting::At(double u, double v) const {
  const double r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / (norm_px * norm_px);
  return 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
}

cv::Mat Vignetting::GainImage(int width, int height) const {
  cv::Mat gain(height, width, CV_32FC1);
  for (int v = 0; v < height; ++v) {
    auto* row = gain.ptr<float>(v);
    for (int u = 0; u < width; ++u) row[u] = static_cast<float>(At(u, v));
  }
  return gain;
}

Vignetting VignettingFor(const io::Camera& camera, double k1, double k2, double k3) {
  Vignetting v;
  v.k1 = k1;
  v.k2 = k2;
  v.k3 = k3;
  v.cx = camera.intrinsics().cx;
  v.cy = camera.intrinsics().cy;
  v.norm_px = 0.5 * std::hypot(camera.width(), camera.height());
  return v;
}

RayTable::RayTable(const io::Camera& camera)
    : camera_(camera),
      width_(camera.width()),
      height_(camera.height()),
      rays_(static_cast<std::size_t>(width_) * height_) {
  cv::parallel_for_(cv::Range(0, height_), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      for (int u = 0; u < width_; ++u) {
        rays_[static_cast<std::size_t>(v) * width_ + u] =
            camera.Unproject(Eigen::Vector2d(u, v)).normalized().cast<float>();
      }
    }
  });
}

namespace {

// Radiance reaching the camera along one ray (albedo times LED irradiance), RGB.
Eigen::Vector3f Shade(const std::optional<WallHit>& hit, const Eigen::Vector3d& dir,
                      const ImageFormation& f) {
  if (!hit) return Eigen::Vector3f::Zero();
  const double cos_incidence = std::abs(dir.dot(hit->normal));
  const double e = f.led_power * cos_incidence / (hit->range_m * hit->range_m) + f.ambient;
  return hit->albedo * static_cast<float>(e);
}

// A row's rays (x, y, z floats in a row) turned into the world: r x for each, in doubles.
FLUE_VECTOR_CLONES void RotateRays(const float* __restrict xyz, std::size_t n,
                                   const Eigen::Matrix3d& r, double* __restrict dx,
                                   double* __restrict dy, double* __restrict dz) {
  const double r00 = r(0, 0), r01 = r(0, 1), r02 = r(0, 2), r10 = r(1, 0), r11 = r(1, 1),
               r12 = r(1, 2), r20 = r(2, 0), r21 = r(2, 1), r22 = r(2, 2);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    dx[i] = r00 * x + r01 * y + r02 * z;
    dy[i] = r10 * x + r11 * y + r12 * z;
    dz[i] = r20 * x + r21 * y + r22 * z;
  }
}

// One pose's image into `out`: added to it, or (first) written over what it held.
void RenderOnce(const Chimney& chimney, const RayTable& rays,
                const Eigen::Isometry3d& world_from_cam, const ImageFormation& f,
                const cv::Mat& gain, float weight, bool first, cv::Mat& out) {
  const Eigen::Matrix3d rotation = world_from_cam.linear();
  const Eigen::Vector3d origin = world_from_cam.translation();
  const cv::Rect region = f.RegionIn(rays.width(), rays.height());
  const int n = std::max(1, f.supersample);
  cv::parallel_for_(cv::Range(region.y, region.y + region.height), [&](const cv::Range& range) {
    thread_local RayBatch batch;  // kept: a stripe is as short as a row
    batch.Resize(static_cast<std::size_t>(region.width));
    for (int v = range.start; v < range.end; ++v) {
      auto* row = out.ptr<cv::Vec3f>(v);
      const float* g = f.vignetting && !gain.empty() ? gain.ptr<float>(v) : nullptr;
      if (n == 1) {  // the row's base-shape exits together
        RotateRays(rays.At(region.x, v).data(), batch.dx.size(), rotation, batch.dx.data(),
                   batch.dy.data(), batch.dz.data());
        chimney.BaseExits(origin, &batch);
      }
      for (int u = region.x; u < region.x + region.width; ++u) {
        Eigen::Vector3f radiance = Eigen::Vector3f::Zero();
        if (n == 1) {
          const auto i = static_cast<std::size_t>(u - region.x);
          const Eigen::Vector3d dir(batch.dx[i], batch.dy[i], batch.dz[i]);
          radiance = Shade(chimney.IntersectAt(origin, dir, batch, i), dir, f);
        } else {
          for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
              const Eigen::Vector2d sub(u - 0.5 + (i + 0.5) / n, v - 0.5 + (j + 0.5) / n);
              const Eigen::Vector3d dir = rotation * rays.camera().Unproject(sub).normalized();
              radiance += Shade(chimney.Intersect(origin, dir), dir, f);
            }
          }
          radiance /= static_cast<float>(n * n);
        }
        const float w = weight * (g ? g[u] : 1.0f);
        // Albedo is RGB; OpenCV images are BGR.
        const cv::Vec3f value(radiance.z() * w, radiance.y() * w, radiance.x() * w);
        row[u] = first ? value : row[u] + value;
      }
    }
  });
}

}  // namespace

void RenderLinear(const Chimney& chimney, const RayTable& rays, const PoseAt& world_from_cam,
                  const ImageFormation& formation, const cv::Mat& vignetting_gain, cv::Mat* out) {
  out->create(rays.height(), rays.width(), CV_32FC3);
  // Outside the region nothing is rendered: black. Inside, the first pose writes every pixel.
  if (formation.RegionIn(rays.width(), rays.height()).area() != rays.width() * rays.height())
    out->setTo(cv::Scalar::all(0));
  const int samples = std::max(1, formation.blur_samples);
  for (int i = 0; i < samples; ++i) {
    const double dt = samples == 1 ? 0.0 : formation.exposure_s * ((i + 0.5) / samples - 0.5);
    RenderOnce(chimney, rays, world_from_cam(dt), formation, vignetting_gain, 1.0f / samples,
               i == 0, *out);
  }
}

cv::Mat RenderLinear(const Chimney& chimney, const RayTable& rays, const PoseAt& world_from_cam,
                     const ImageFormation& formation, const cv::Mat& vignetting_gain) {
  cv::Mat out;
  RenderLinear(chimney, rays, world_from_cam, formation, vignetting_gain, &out);
  return out;
}

namespace {

// One image row's values: exposure, shot and read noise (ApproxGaussian of two hashes of the
// value's index), rounding to 8 bits.
template <bool kNoise>
FLUE_VECTOR_CLONES void SensorRow(const float* __restrict in, std::uint8_t* __restrict out, int n,
                                  std::uint32_t first, std::uint32_t seed_a, std::uint32_t seed_b,
                                  float gain, float read2, float shot) {
  for (int i = 0; i < n; ++i) {
    float dn = gain * in[i];
    if constexpr (kNoise) {
      const std::uint32_t index = first + static_cast<std::uint32_t>(i);
      const float gaussian = ApproxGaussian(Hash32(index ^ seed_a), Hash32(index ^ seed_b));
      dn += std::sqrt(read2 + shot * std::max(0.0f, dn)) * gaussian;
    }
    // Non-negative after the clamp, so adding 0.5 and truncating rounds (lround is a libm call).
    const float level = std::min(std::max(dn, 0.0f), 255.0f) + 0.5f;
    out[i] = static_cast<std::uint8_t>(static_cast<std::int32_t>(level));
  }
}

}  // namespace

cv::Mat ToSensorImage(const cv::Mat& linear, const ImageFormation& f, std::uint64_t noise_key) {
  cv::Mat image;
  ToSensorImage(linear, f, noise_key, &image);
  return image;
}

void ToSensorImage(const cv::Mat& linear, const ImageFormation& f, std::uint64_t noise_key,
                   cv::Mat* out) {
  out->create(linear.rows, linear.cols, CV_8UC3);
  cv::Mat& image = *out;
  const std::uint64_t key = Mix(noise_key);
  const auto seed_a = static_cast<std::uint32_t>(key),
             seed_b = static_cast<std::uint32_t>(key >> 32);
  const auto gain = static_cast<float>(255.0 * f.exposure);
  const auto read2 = static_cast<float>(f.read_noise_dn * f.read_noise_dn);
  const auto shot = static_cast<float>(f.shot_noise_dn2);
  const int n = linear.cols * 3;
  cv::parallel_for_(cv::Range(0, linear.rows), [&](const cv::Range& range) {
    for (int v = range.start; v < range.end; ++v) {
      const auto first = static_cast<std::uint32_t>(v) * static_cast<std::uint32_t>(n);
      (f.noise ? SensorRow<true> : SensorRow<false>)(linear.ptr<float>(v),
                                                     image.ptr<std::uint8_t>(v), n, first, seed_a,
                                                     seed_b, gain, read2, shot);
    }
  });
}

}  // namespace flue::sim
