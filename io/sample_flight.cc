#include "io/sample_flight.h"

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/error.h"
#include "io/frame_index.h"
#include "io/kalibr.h"
#include "io/pose_file.h"
#include "io/trajectory.h"

namespace flue::io {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kStartNs = 1'700'000'000'000'000'000LL;
constexpr double kPoseRateHz = 100.0;
constexpr double kAngularRateRadS = 0.25;
constexpr double kClimbRateMS = 0.08;

// Body frame: x forward, y left, z up. Each camera looks along body x and is
// turned 90 degrees about its optical axis: image x points down, image y left.
Eigen::Isometry3d BodyFromCam(double height_m) {
  Eigen::Isometry3d body_from_cam = Eigen::Isometry3d::Identity();
  body_from_cam.linear() << 0, 0, 1,  //
      0, 1, 0,                        //
      -1, 0, 0;
  body_from_cam.translation() = Eigen::Vector3d(0.05, 0.0, height_m);
  return body_from_cam;
}

Eigen::Isometry3d WorldFromBodyAt(const SampleFlightOptions& o, double t_s) {
  const double phi = kAngularRateRadS * t_s;
  const double r = o.chimney_radius_m - o.standoff_m;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() =
      Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), 1.0 + kClimbRateMS * t_s);
  return pose;
}

// Brick albedo (grey levels, BGR) at wall coordinates: 25 x 6.5 cm bricks in
// running bond with 1 cm mortar joints; a per-brick tint keeps it matchable.
cv::Vec3b BrickColour(double arc_m, double z_m) {
  const double course = std::floor(z_m / 0.075);
  const double shifted = arc_m + (static_cast<int>(course) % 2 ? 0.13 : 0.0);
  const double brick = std::floor(shifted / 0.26);
  const bool joint = z_m - course * 0.075 < 0.01 || shifted - brick * 0.26 < 0.01;
  if (joint) return {150, 160, 165};
  const unsigned hash =
      static_cast<unsigned>(brick * 73856093.0) ^ static_cast<unsigned>(course * 19349663.0);
  const double tint = 0.75 + 0.25 * ((hash % 1000u) / 1000.0);
  return {static_cast<uchar>(50 * tint), static_cast<uchar>(70 * tint),
          static_cast<uchar>(150 * tint)};
}

cv::Mat RenderView(const SampleFlightOptions& o, const Camera& camera,
                   const Eigen::Isometry3d& world_from_cam) {
  cv::Mat image(camera.height(), camera.width(), CV_8UC3);
  const double radius = o.chimney_radius_m;
  cv::parallel_for_(cv::Range(0, camera.height()), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      for (int u = 0; u < camera.width(); ++u) {
        const Eigen::Vector3d d = world_from_cam.linear() * camera.Unproject({u, v}).normalized();
        const Eigen::Vector3d p = world_from_cam.translation();
        // Inside the cylinder x^2 + y^2 = R^2: the positive root.
        const double a = d.x() * d.x() + d.y() * d.y();
        const double b = 2 * (p.x() * d.x() + p.y() * d.y());
        const double c = p.x() * p.x() + p.y() * p.y() - radius * radius;
        const double s = a > 1e-12 ? (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a) : 1e9;
        const Eigen::Vector3d hit = p + s * d;
        const double theta = std::atan2(hit.y(), hit.x()) + M_PI;
        const cv::Vec3b albedo = BrickColour(theta * radius, hit.z());
        // LED beside the lens: light falls off with distance and incidence angle.
        const double cos_incidence = std::abs(Eigen::Vector2d(hit.x(), hit.y())
                                                  .normalized()
                                                  .dot(Eigen::Vector2d(d.x(), d.y()).normalized()));
        const double light = std::min(1.6, 2.2 * cos_incidence / (s * s));
        image.at<cv::Vec3b>(v, u) = albedo * light;
      }
    }
  });
  return image;
}

}  // namespace

std::string SampleFlightOptions::Check() const {
  if (out_dir.empty()) return "no output folder given";
  if (stereo_pairs < 2) return "a sample needs at least 2 stereo pairs";
  if (width < 16 || height < 16 || width > 1920 * 2 || height > 1200 * 2) {
    return "image size must be between 16x16 and 3840x2400";
  }
  if (!(rate_hz > 0 && rate_hz <= 200)) return "frame rate must be in (0, 200] Hz";
  if (!(standoff_m > 0 && standoff_m < chimney_radius_m)) {
    return "standoff must be positive and less than the chimney radius";
  }
  if (!(baseline_m > 0 && baseline_m < 1)) return "baseline must be in (0, 1) m";
  return {};
}

std::vector<CameraCalibration> SampleRig(const SampleFlightOptions& o) {
  // The 1920x1200 camera has fx = fy = 1100 px; smaller sizes scale with width.
  const double scale = o.width / 1920.0;
  const PinholeIntrinsics k{1100 * scale, 1100 * scale, (o.width - 1) / 2.0 + 3 * scale,
                            (o.height - 1) / 2.0 - 2 * scale};
  std::vector<CameraCalibration> cams(2);
  for (int i = 0; i < 2; ++i) {
    cams[i].name = "cam" + std::to_string(i);
    cams[i].camera = Camera(o.width, o.height, k, DistortionModel::kRadTan,
                            {-0.08 + 0.01 * i, 0.01, 0.0005, -0.0003});
    cams[i].cam_from_body = BodyFromCam(i == 0 ? o.baseline_m / 2 : -o.baseline_m / 2).inverse();
    cams[i].has_cam_from_body = true;
    cams[i].rate_hz = o.rate_hz;
  }
  cams[1].cam_from_previous = cams[1].cam_from_body * cams[0].cam_from_body.inverse();
  return cams;
}

SampleFlightSummary WriteSampleFlight(const SampleFlightOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const fs::path root(o.out_dir);
  std::error_code ec;
  if (fs::exists(root) && !fs::is_empty(root, ec)) {
    throw InputError(o.out_dir + ": exists and is not empty; choose a new folder");
  }
  const std::vector<CameraCalibration> cams = SampleRig(o);
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / o.rate_hz));
  SampleFlightSummary summary;
  summary.out_dir = o.out_dir;
  for (const CameraCalibration& cam : cams) {
    const fs::path dir = root / "mav0" / cam.name;
    fs::create_directories(dir / "data", ec);
    if (ec) throw IoError((dir / "data").string() + ": cannot create: " + ec.message());
    std::vector<FrameRecord> frames;
    for (int i = 0; i < o.stereo_pairs; ++i) {
      const std::int64_t t_ns = kStartNs + i * period_ns;
      const Eigen::Isometry3d world_from_cam =
          WorldFromBodyAt(o, (t_ns - kStartNs) * 1e-9) * cam.cam_from_body.inverse();
      const std::string file = std::to_string(t_ns) + ".png";
      const std::string path = (dir / "data" / file).string();
      if (!cv::imwrite(path, RenderView(o, cam.camera, world_from_cam))) {
        throw IoError(path + ": cannot write image");
      }
      frames.push_back({t_ns, file, 0});
      ++summary.images;
      ReportProgress(o.progress,
                     {"rendering", summary.images, 2 * static_cast<std::size_t>(o.stereo_pairs)});
    }
    WriteFrameCsv((dir / "data.csv").string(), FrameIndex((dir / "data").string(), frames));
    WriteEurocSensorYaml((dir / "sensor.yaml").string(), cam);
  }
  WriteCamchain((root / "camchain.yaml").string(), cams);
  // Poses from half a second before the first frame to half a second after the last.
  const double duration_s = (o.stereo_pairs - 1) / o.rate_hz;
  std::vector<StampedPose> poses;
  for (int i = -static_cast<int>(kPoseRateHz / 2);; ++i) {
    const double t_s = i / kPoseRateHz;
    if (t_s > duration_s + 0.5) break;
    poses.push_back(
        {kStartNs + static_cast<std::int64_t>(std::llround(t_s * 1e9)), WorldFromBodyAt(o, t_s)});
  }
  const fs::path pose_dir = root / "mav0" / "state_groundtruth_estimate0";
  fs::create_directories(pose_dir, ec);
  if (ec) throw IoError(pose_dir.string() + ": cannot create: " + ec.message());
  WriteEurocPoses((pose_dir / "data.csv").string(), Trajectory(poses));
  summary.poses = poses.size();
  summary.duration_s = duration_s;
  return summary;
}

}  // namespace flue::io
