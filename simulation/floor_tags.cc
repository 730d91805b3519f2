#include "simulation/floor_tags.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/json_file.h"
#include "io/kalibr.h"
#include "io/tag_corners.h"
#include "simulation/noise.h"
#include "simulation/renderer.h"

namespace flue::sim {

namespace {

// apriltag_to_image draws 10 x 10 cells for tag36h11: a white quiet zone of one cell
// around the 8-cell black square. The LED panel adds one more white cell each side.
constexpr int kCells = 10;
constexpr double kPanelHalfCells = 6.0;  // from the tag's centre, in cells of size / 8
constexpr float kPanelWhite = 0.9f;      // self-lit: independent of the vehicle's LED
constexpr float kPanelBlack = 0.04f;

std::array<std::uint8_t, 100> TagPattern(int id) {
  apriltag_family_t* family = tag36h11_create();
  if (id < 0 || static_cast<std::uint32_t>(id) >= family->ncodes) {
    tag36h11_destroy(family);
    throw InputError("tag36h11 has no tag id " + std::to_string(id) + "; too many floor tags");
  }
  image_u8_t* image = apriltag_to_image(family, id);
  std::array<std::uint8_t, 100> cells{};
  for (int y = 0; y < kCells; ++y) {
    for (int x = 0; x < kCells; ++x) cells[y * kCells + x] = image->buf[y * image->stride + x];
  }
  image_u8_destroy(image);
  tag36h11_destroy(family);
  return cells;
}

double PanelRadiusM(double tag_size_m) { return std::sqrt(2.0) * kPanelHalfCells * tag_size_m / 8; }

}  // namespace

std::string FloorTagOptions::Check() const {
  if (!(tag_size_m > 0.02 && tag_size_m < 0.5)) return "tag size must be in (0.02, 0.5) m";
  if (!(spacing_m >= 2.5 * tag_size_m)) return "tag spacing must be at least 2.5 tag sizes";
  if (wall_margin_m < 0) return "wall margin must not be negative";
  if (width < 32 || height < 20 || width > 3840 || height > 2400)
    return "down camera size must be 32x20 to 3840x2400";
  if (supersample < 1 || supersample > 8) return "supersampling must be in [1, 8]";
  return {};
}

std::vector<FloorTag> LayFloorTags(const Chimney& chimney, const FloorTagOptions& o,
                                   std::uint64_t seed) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const double floor_z = chimney.params().z_min_m;
  const double room = chimney.InRadius(floor_z) - o.wall_margin_m;
  const double panel = PanelRadiusM(o.tag_size_m);
  const double jitter = 0.5 * (o.spacing_m / 2 - panel);
  const int half = static_cast<int>(std::floor(room / o.spacing_m));
  std::vector<FloorTag> tags;
  for (int j = -half; j <= half; ++j) {
    for (int i = -half; i <= half; ++i) {
      const std::uint64_t key = Hash(seed, static_cast<std::uint64_t>(std::int64_t{j} + 1000),
                                     static_cast<std::uint64_t>(std::int64_t{i} + 1000));
      const Eigen::Vector2d centre =
          o.spacing_m * Eigen::Vector2d(i, j) +
          jitter * Eigen::Vector2d(2 * Uniform(Hash(key, 1)) - 1, 2 * Uniform(Hash(key, 2)) - 1);
      if (centre.norm() + panel > room) continue;
      const double yaw = 2 * M_PI * Uniform(Hash(key, 3));
      FloorTag& tag = tags.emplace_back();
      tag.size_m = o.tag_size_m;
      // Read from above: x along the yaw, y to its right seen from above, z into the floor.
      tag.world_from_tag.linear() << std::cos(yaw), std::sin(yaw), 0, std::sin(yaw), -std::cos(yaw),
          0, 0, 0, -1;
      tag.world_from_tag.translation() = Eigen::Vector3d(centre.x(), centre.y(), floor_z);
      const auto corners = io::TagCornersInTag(o.tag_size_m);
      for (int k = 0; k < 4; ++k) tag.corners_in_world[k] = tag.world_from_tag * corners[k];
    }
  }
  // Ids from the floor's centre outwards: tag 0, the default origin of a tag map, lies
  // where the vehicle starts.
  std::stable_sort(tags.begin(), tags.end(), [](const FloorTag& a, const FloorTag& b) {
    return a.world_from_tag.translation().head<2>().norm() <
           b.world_from_tag.translation().head<2>().norm();
  });
  for (std::size_t i = 0; i < tags.size(); ++i) tags[i].id = static_cast<int>(i);
  return tags;
}

io::CameraCalibration DownCamera(const FloorTagOptions& o, double rate_hz,
                                 const io::CameraCalibration& previous) {
  const double s = o.width / 752.0;
  io::CameraCalibration c;
  c.name = "cam2";
  const io::PinholeIntrinsics k{450.0 * s, 450.0 * s, (o.width - 1) / 2.0 + 3 * s,
                                (o.height - 1) / 2.0 - 2 * s};
  c.camera =
      io::Camera(o.width, o.height, k, io::DistortionModel::kRadTan, {-0.08, 0.02, 1e-4, -2e-4});
  // Camera z along the body's -z (down), x along the body's -y, y along -x.
  Eigen::Isometry3d body_from_cam = Eigen::Isometry3d::Identity();
  body_from_cam.linear() << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  body_from_cam.translation() = Eigen::Vector3d(0, 0, -0.1);
  c.cam_from_body = body_from_cam.inverse();
  c.has_cam_from_body = true;
  c.cam_from_previous = c.cam_from_body * previous.cam_from_body.inverse();
  c.rate_hz = rate_hz;
  return c;
}

FloorRenderer::FloorRenderer(const Chimney& chimney, std::vector<FloorTag> tags,
                             const io::Camera& camera, int supersample)
    : chimney_(chimney),
      tags_(std::move(tags)),
      camera_(camera),
      supersample_(std::max(1, supersample)) {
  for (const FloorTag& t : tags_) patterns_.push_back(TagPattern(t.id));
  const int w = camera.width(), h = camera.height();
  corner_rays_.resize(static_cast<std::size_t>(w + 1) * (h + 1));
  for (int v = 0; v <= h; ++v) {
    for (int u = 0; u <= w; ++u) {
      corner_rays_[static_cast<std::size_t>(v) * (w + 1) + u] =
          camera.Unproject(Eigen::Vector2d(u - 0.5, v - 0.5)).cast<float>();
    }
  }
  floor_z_ = chimney.params().z_min_m;
  floor_radius_ = chimney.InRadius(floor_z_);
  // Square cells of a panel's diameter, each listing the panels that reach into it.
  double panel = 0;
  for (const FloorTag& t : tags_) {
    panel = std::max(panel, PanelRadiusM(t.size_m));
    tag_from_world_.push_back(t.world_from_tag.inverse());
  }
  cell_m_ = std::max(2 * panel, 1e-3);
  grid_n_ = 2 * static_cast<int>(std::ceil(floor_radius_ / cell_m_)) + 2;
  grid_origin_ = -cell_m_ * grid_n_ / 2;
  grid_.resize(static_cast<std::size_t>(grid_n_) * grid_n_);
  for (std::size_t a = 0; a < tags_.size(); ++a) {
    const Eigen::Vector3d& p = tags_[a].world_from_tag.translation();
    const double r = PanelRadiusM(tags_[a].size_m);
    const auto cell = [&](double x) {
      return std::clamp(static_cast<int>(std::floor((x - grid_origin_) / cell_m_)), 0, grid_n_ - 1);
    };
    for (int j = cell(p.y() - r); j <= cell(p.y() + r); ++j) {
      for (int i = cell(p.x() - r); i <= cell(p.x() + r); ++i) {
        grid_[static_cast<std::size_t>(j) * grid_n_ + i].push_back(static_cast<int>(a));
      }
    }
  }
}

float FloorRenderer::FloorRadiance(const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& dir) const {
  if (!(dir.z() < 0 && origin.z() > floor_z_)) return -1;
  const double t = (floor_z_ - origin.z()) / dir.z();
  const Eigen::Vector3d p = origin + t * dir;
  if (p.head<2>().squaredNorm() >= floor_radius_ * floor_radius_) return -1;
  const auto i = static_cast<int>(std::floor((p.x() - grid_origin_) / cell_m_));
  const auto j = static_cast<int>(std::floor((p.y() - grid_origin_) / cell_m_));
  if (i >= 0 && j >= 0 && i < grid_n_ && j < grid_n_) {
    for (const int a : grid_[static_cast<std::size_t>(j) * grid_n_ + i]) {
      const Eigen::Vector3d q = tag_from_world_[a] * p;
      const double cells_per_m = 8 / tags_[a].size_m;
      const double cx = q.x() * cells_per_m, cy = q.y() * cells_per_m;
      if (std::abs(cx) > kPanelHalfCells || std::abs(cy) > kPanelHalfCells) continue;
      const auto x = static_cast<int>(std::floor(cx + kCells / 2.0));
      const auto y = static_cast<int>(std::floor(cy + kCells / 2.0));
      if (x < 0 || y < 0 || x >= kCells || y >= kCells) return kPanelWhite;
      return patterns_[a][y * kCells + x] > 127 ? kPanelWhite : kPanelBlack;
    }
  }
  // Concrete and soot, lit by the vehicle's LED (ImageFormation's defaults).
  const ImageFormation f;
  const double range2 = (t * dir).squaredNorm();
  const double cos = (origin.z() - floor_z_) / std::sqrt(range2);
  const double albedo = 0.12 + 0.25 * ValueNoise(p.x() / 0.02, p.y() / 0.02, 0xf100);
  return static_cast<float>(albedo * (f.led_power * cos / range2 + f.ambient));
}

float FloorRenderer::WallRadiance(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const {
  const Eigen::Vector3d unit = dir.normalized();
  const auto hit = chimney_.Intersect(origin, unit);
  if (!hit) return 0;
  const ImageFormation f;
  const double e =
      f.led_power * std::abs(unit.dot(hit->normal)) / (hit->range_m * hit->range_m) + f.ambient;
  return static_cast<float>(hit->albedo.mean() * e);
}

cv::Mat FloorRenderer::Render(const Eigen::Isometry3d& world_from_cam, bool noise,
                              std::uint64_t noise_key) const {
  const int w = camera_.width(), h = camera_.height(), n = supersample_;
  const Eigen::Matrix3d rotation = world_from_cam.linear();
  const Eigen::Vector3d origin = world_from_cam.translation();
  cv::Mat linear(h, w, CV_32FC3);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      auto* row = linear.ptr<cv::Vec3f>(v);
      for (int u = 0; u < w; ++u) {
        const auto at = [&](int du, int dv) -> Eigen::Vector3d {
          return corner_rays_[static_cast<std::size_t>(v + dv) * (w + 1) + u + du].cast<double>();
        };
        const Eigen::Vector3d r00 = at(0, 0), r10 = at(1, 0), r01 = at(0, 1), r11 = at(1, 1);
        float sum = 0;
        float wall = -1;  // one ray per pixel for the wall, where a sub-ray misses the floor
        for (int j = 0; j < n; ++j) {
          const double b = (j + 0.5) / n;
          for (int i = 0; i < n; ++i) {
            // The lens' rays vary smoothly: bilinear between the pixel's corner rays.
            const double a = (i + 0.5) / n;
            const Eigen::Vector3d ray =
                (1 - b) * ((1 - a) * r00 + a * r10) + b * ((1 - a) * r01 + a * r11);
            float value = FloorRadiance(origin, rotation * ray);
            if (value < 0) {
              if (wall < 0)
                wall = WallRadiance(origin, rotation * (0.25 * (r00 + r10 + r01 + r11)));
              value = wall;
            }
            sum += value;
          }
        }
        row[u] = cv::Vec3f::all(sum / static_cast<float>(n * n));
      }
    }
  });
  // The lens' blur (a Gaussian of 0.6 px): real edges are smooth where the supersampled
  // box filter leaves a quantised ramp.
  cv::GaussianBlur(linear, linear, cv::Size(0, 0), 0.6);
  ImageFormation formation;
  formation.noise = noise;
  cv::Mat colour, grey;
  ToSensorImage(linear, formation, noise_key, &colour);
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

void RenderDownCamera(const FloorRenderer& renderer, const HelixPath& path,
                      const io::CameraCalibration& cam2, int frames, std::int64_t start_ns,
                      std::int64_t period_ns, bool noise, std::uint64_t seed,
                      const std::string& root, const ProgressCallback& progress) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(root) / "mav0" / cam2.name;
  std::error_code ec;
  fs::create_directories(dir / "data", ec);
  if (ec) throw IoError((dir / "data").string() + ": cannot create: " + ec.message());
  const Eigen::Isometry3d body_from_cam = cam2.cam_from_body.inverse();
  std::vector<io::FrameRecord> records;
  for (int i = 0; i < frames; ++i) {
    const std::int64_t t_ns = start_ns + i * period_ns;
    const double t_s = static_cast<double>(i * period_ns) * 1e-9;
    const cv::Mat image = renderer.Render(path.WorldFromBody(t_s) * body_from_cam, noise,
                                          Hash(seed, static_cast<std::uint64_t>(i), 2));
    const std::string file = std::to_string(t_ns) + ".png";
    const fs::path png = dir / "data" / file;
    if (!cv::imwrite(png.string(), image)) throw IoError(png.string() + ": cannot write image");
    records.push_back({t_ns, file, 0});
    ReportProgress(progress, {"down camera", static_cast<std::size_t>(i + 1),
                              static_cast<std::size_t>(frames)});
  }
  io::WriteFrameCsv((dir / "data.csv").string(), io::FrameIndex((dir / "data").string(), records));
  io::WriteEurocSensorYaml((dir / "sensor.yaml").string(), cam2);
}

void WriteTagsJson(const std::string& path, const std::vector<FloorTag>& tags) {
  nlohmann::json j;
  j["family"] = "tag36h11";
  j["frame"] =
      "world (z up, the floor at the chimney section's z_min_m); tag frame as apriltag_pose: "
      "origin at the centre, x right and y down in the tag image, z into the floor; size = edge "
      "of the black square; corners in apriltag_detection_t::p order";
  j["tags"] = nlohmann::json::array();
  for (const FloorTag& t : tags) {
    nlohmann::json corners = nlohmann::json::array();
    for (const Eigen::Vector3d& c : t.corners_in_world) corners.push_back({c.x(), c.y(), c.z()});
    const Eigen::Quaterniond q(t.world_from_tag.linear());
    const Eigen::Vector3d p = t.world_from_tag.translation();
    j["tags"].push_back({{"id", t.id},
                         {"size_m", t.size_m},
                         {"position_m", {p.x(), p.y(), p.z()}},
                         {"orientation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                         {"corners_m", corners}});
  }
  io::WriteJsonFile(path, j);
}

}  // namespace flue::sim
