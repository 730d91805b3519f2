#include "app/review/review_model.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unordered_map>

#include "io/error.h"
#include "vtk/vtk_mesh.h"

namespace flue::review {
namespace fs = std::filesystem;

Eigen::Vector2d Viewport::ImageAt(const Eigen::Vector2d& screen) const {
  return centre + (screen - screen_px / 2) / zoom;
}

Eigen::Vector2d Viewport::ScreenAt(const Eigen::Vector2d& image) const {
  return (image - centre) * zoom + screen_px / 2;
}

void Viewport::Pan(const Eigen::Vector2d& screen_delta) { centre -= screen_delta / zoom; }

void Viewport::ZoomAbout(const Eigen::Vector2d& screen, double factor, double min_zoom,
                         double max_zoom) {
  const Eigen::Vector2d anchor = ImageAt(screen);
  zoom = std::clamp(zoom * factor, min_zoom, max_zoom);
  centre = anchor - (screen - screen_px / 2) / zoom;
}

void Viewport::Fit(const Eigen::Vector2i& image_size) {
  centre = image_size.cast<double>() / 2;
  zoom = std::min(screen_px.x() / image_size.x(), screen_px.y() / image_size.y());
}

int LevelFor(const io::DeepZoomInfo& dzi, double zoom) {
  // Level L has 2^(L - max) level pixels per image pixel.
  const int level = dzi.max_level + static_cast<int>(std::ceil(std::log2(zoom) - 1e-9));
  return std::clamp(level, 0, dzi.max_level);
}

Eigen::AlignedBox2d TileImageRect(const io::DeepZoomInfo& dzi, const TileKey& key) {
  const Eigen::Vector2i size = dzi.LevelSize(key.level);
  const cv::Rect r =
      io::DeepZoomTileRect(key.col, key.row, {size.x(), size.y()}, dzi.tile_px, dzi.overlap);
  const double to_image = 1 / dzi.LevelScale(key.level);
  return {Eigen::Vector2d(r.x, r.y) * to_image, Eigen::Vector2d(r.br().x, r.br().y) * to_image};
}

std::vector<TileDraw> VisibleTiles(const io::DeepZoomInfo& dzi, const Viewport& view) {
  return VisibleTiles(dzi, view, LevelFor(dzi, view.zoom));
}

std::vector<TileDraw> VisibleTiles(const io::DeepZoomInfo& dzi, const Viewport& view, int level) {
  level = std::clamp(level, 0, dzi.max_level);
  const double scale = dzi.LevelScale(level);
  const Eigen::Vector2i size = dzi.LevelSize(level);
  const Eigen::Vector2d lo = view.ImageAt({0, 0}) * scale,
                        hi = view.ImageAt(view.screen_px) * scale;
  const auto first = [&](double x) {
    return std::max(0, static_cast<int>(std::floor(x / dzi.tile_px)));
  };
  const auto last = [&](double x, int n) {
    return std::min((n - 1) / dzi.tile_px, static_cast<int>(std::floor(x / dzi.tile_px)));
  };
  std::vector<TileDraw> out;
  if (hi.x() <= 0 || hi.y() <= 0 || lo.x() >= size.x() || lo.y() >= size.y()) return out;
  for (int row = first(lo.y()); row <= last(hi.y(), size.y()); ++row)
    for (int col = first(lo.x()); col <= last(hi.x(), size.x()); ++col) {
      const TileKey key{level, col, row};
      out.push_back({key, TileImageRect(dzi, key)});
    }
  return out;
}

std::vector<SourceView> ImagesSeeing(const io::Dataset& flight, const Eigen::Vector3d& point,
                                     const Eigen::Vector3d& inward_normal,
                                     const SourceViewOptions& o) {
  std::vector<SourceView> views;
  const double cos_max = std::cos(o.max_angle_deg * M_PI / 180);
  for (std::size_t c = 0; c < flight.cameras.size(); ++c) {
    const io::CameraStream& stream = flight.cameras[c];
    const io::Camera& camera = stream.calibration.camera;
    const Eigen::Isometry3d body_from_cam = stream.calibration.cam_from_body.inverse();
    const Eigen::Vector2d centre(camera.width() / 2.0, camera.height() / 2.0);
    for (std::size_t f = 0; f < stream.frames.size(); ++f) {
      const io::PoseSample pose = flight.BodyPoseAtFrame(c, f);
      if (pose.status != io::PoseLookup::kOk) continue;
      SourceView v;
      v.world_from_body = pose.world_from_body;
      v.world_from_cam = pose.world_from_body * body_from_cam;
      const Eigen::Vector3d to_camera = v.world_from_cam.translation() - point;
      v.distance_m = to_camera.norm();
      if (!(v.distance_m > 1e-6) || v.distance_m > o.max_distance_m) continue;
      const double cos_angle = inward_normal.dot(to_camera) / v.distance_m;
      if (cos_angle < cos_max) continue;
      const Eigen::Vector3d in_cam = v.world_from_cam.inverse() * point;
      if (in_cam.z() <= 0) continue;
      const std::optional<Eigen::Vector2d> px = camera.Project(in_cam);
      if (!px || !camera.Contains(*px)) continue;
      v.camera = c;
      v.frame = f;
      v.path = stream.frames.PathOf(f);
      v.pixel = *px;
      v.angle_deg = std::acos(std::min(1.0, cos_angle)) * 180 / M_PI;
      const double r = (*px - centre).norm() / centre.norm();
      v.score = cos_angle * (1 - 0.5 * r * r);
      views.push_back(std::move(v));
    }
  }
  std::sort(views.begin(), views.end(),
            [](const SourceView& a, const SourceView& b) { return a.score > b.score; });
  if (views.size() > o.max_views) views.resize(o.max_views);
  return views;
}

Eigen::Vector3d OrbitCamera::Eye() const {
  // A horizontal frame around `up`.
  const Eigen::Vector3d z = up.normalized();
  Eigen::Vector3d x = z.unitOrthogonal();
  if (std::abs(z.dot(Eigen::Vector3d::UnitZ())) > 0.5)
    x = (Eigen::Vector3d::UnitX() - z.x() * z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  const double yaw = yaw_deg * M_PI / 180, pitch = pitch_deg * M_PI / 180;
  const Eigen::Vector3d dir =
      std::cos(pitch) * (std::cos(yaw) * x + std::sin(yaw) * y) + std::sin(pitch) * z;
  return target + distance_m * dir;
}

Eigen::Matrix4d OrbitCamera::ClipFromWorld(double aspect) const {
  const Eigen::Vector3d eye = Eye();
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d side = f.cross(up.normalized());
  if (side.norm() < 1e-9) side = f.unitOrthogonal();
  side.normalize();
  const Eigen::Vector3d u = side.cross(f);
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  view.block<1, 3>(0, 0) = side.transpose();
  view.block<1, 3>(1, 0) = u.transpose();
  view.block<1, 3>(2, 0) = -f.transpose();
  view(0, 3) = -side.dot(eye);
  view(1, 3) = -u.dot(eye);
  view(2, 3) = f.dot(eye);
  const double t = 1 / std::tan(fov_deg * M_PI / 360);
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  projection(0, 0) = t / aspect;
  projection(1, 1) = t;
  projection(2, 2) = (far_m + near_m) / (near_m - far_m);
  projection(2, 3) = 2 * far_m * near_m / (near_m - far_m);
  projection(3, 2) = -1;
  return projection * view;
}

std::optional<Eigen::Vector2d> OrbitCamera::ScreenAt(const Eigen::Vector3d& world,
                                                     const Eigen::Vector2d& screen_px) const {
  const Eigen::Vector4d clip = ClipFromWorld(screen_px.x() / screen_px.y()) * world.homogeneous();
  if (clip.w() <= 1e-9) return std::nullopt;
  const Eigen::Vector2d ndc = clip.head<2>() / clip.w();
  return Eigen::Vector2d((ndc.x() + 1) / 2 * screen_px.x(), (1 - ndc.y()) / 2 * screen_px.y());
}

void OrbitCamera::Frame(const io::WallImageGrid& wall) {
  const Eigen::Isometry3d world_from_chimney = wall.axis.ChimneyFromWorld().inverse();
  const double height = wall.v_max_m - wall.v_min_m;
  target = world_from_chimney * Eigen::Vector3d(0, 0, wall.v_min_m + height / 2);
  up = world_from_chimney.linear() * Eigen::Vector3d::UnitZ();
  distance_m = 0.6 * height / std::tan(fov_deg * M_PI / 360) + 2 * wall.axis.radius_m;
  far_m = 4 * distance_m;
  near_m = distance_m / 1000;
}

io::Mesh PreviewMesh(const io::Mesh& mesh, std::size_t max_faces, double* resolution_m) {
  vtk::DecimationSummary summary;
  io::Mesh out = vtk::DecimateMesh(mesh, max_faces, &summary);
  if (resolution_m != nullptr)
    *resolution_m = summary.faces_out < summary.faces_in ? summary.mean_edge_m : 0;
  return out;
}

}  // namespace flue::review
