#include "app/review/review_model.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "app/wall_orthoimage.h"
#include "io/deep_zoom.h"
#include "io/error.h"
#include "io/text_table.h"

namespace flue::review {
namespace fs = std::filesystem;

Eigen::Vector2d WallGrid::UvAt(const Eigen::Vector2d& image_px) const {
  return {u_min_m + image_px.x() * MetresPerPx(), v_max_m - image_px.y() * MetresPerPx()};
}

Eigen::Vector2d WallGrid::ImageAt(const Eigen::Vector2d& uv) const {
  return {(uv.x() - u_min_m) / MetresPerPx(), (v_max_m - uv.y()) / MetresPerPx()};
}

double WallGrid::ThetaDeg(const Eigen::Vector2d& uv) const {
  double t = std::fmod(uv.x() / axis.RadiusAt(uv.y()) * 180 / M_PI, 360.0);
  return t < 0 ? t + 360 : t;
}

Eigen::Vector3d WallGrid::ChimneyPoint(const Eigen::Vector2d& uv, double radial_m) const {
  const double r = axis.RadiusAt(uv.y());
  const double theta = uv.x() / r;
  return {(r + radial_m) * std::cos(theta), (r + radial_m) * std::sin(theta), uv.y()};
}

Eigen::Vector3d WallGrid::WorldPoint(const Eigen::Vector2d& uv, double radial_m) const {
  return axis.ChimneyFromWorld().inverse() * ChimneyPoint(uv, radial_m);
}

Eigen::Vector3d WallGrid::WorldInwardNormal(const Eigen::Vector2d& uv) const {
  const double theta = uv.x() / axis.RadiusAt(uv.y());
  // A cone's wall leans by the taper: its normal tilts along the axis.
  const Eigen::Vector3d n(-std::cos(theta), -std::sin(theta), axis.taper);
  return axis.ChimneyFromWorld().linear().transpose() * n.normalized();
}

WallGrid ReadWallGrid(const std::string& folder_or_json) {
  const fs::path given(folder_or_json);
  const fs::path json_path = fs::is_directory(given) ? given / "wall.json" : given;
  if (!fs::exists(json_path))
    throw InputError(json_path.string() + ": no such file (a `flue unwrap` output folder?)");
  WallGrid g;
  g.folder = json_path.parent_path().string();
  g.axis = app::ReadWallAxis(json_path.string());
  try {
    const nlohmann::json j = nlohmann::json::parse(io::ReadTextFile(json_path.string()));
    g.mm_per_px = j.at("mm_per_px").get<double>();
    g.width_px = j.at("width_px").get<int>();
    g.height_px = j.at("height_px").get<int>();
    g.u_min_m = j.at("u_min_m").get<double>();
    g.v_min_m = j.at("v_min_m").get<double>();
    g.v_max_m = j.at("v_max_m").get<double>();
    g.deviation_range_mm = j.at("deviation").value("false_colour_range_mm", 10.0);
    const nlohmann::json& layers = j.at("layers");
    const auto layer = [&](const char* key) {
      return layers.contains(key) ? (fs::path(g.folder) / layers[key].get<std::string>()).string()
                                  : std::string();
    };
    g.colour_dzi = layer("colour_dzi");
    g.deviation_dzi = layer("deviation_dzi");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(json_path.string() + ": not a flue wall.json (" + e.what() + ")");
  }
  if (!(g.mm_per_px > 0) || g.width_px <= 0 || g.height_px <= 0)
    throw InputError(json_path.string() + ": the wall's size or scale is not positive");
  return g;
}

Eigen::Vector2i DeepZoomInfo::LevelSize(int level) const {
  Eigen::Vector2i s(width, height);
  for (int l = max_level; l > level; --l) s = (s.array() + 1) / 2;
  return s;
}

double DeepZoomInfo::LevelScale(int level) const { return std::ldexp(1.0, level - max_level); }

std::string DeepZoomInfo::TilePath(int level, int col, int row) const {
  return files_dir + "/" + std::to_string(level) + "/" + std::to_string(col) + "_" +
         std::to_string(row) + "." + format;
}

namespace {

// The value of attribute `name` in `element`'s start tag, either quote.
std::optional<std::string> Attribute(const std::string& xml, const std::string& element,
                                     const std::string& name) {
  const std::regex tag("<\\s*(?:\\w+:)?" + element + "\\b([^>]*)>");
  std::smatch m;
  if (!std::regex_search(xml, m, tag)) return std::nullopt;
  const std::string attributes = m[1].str();
  const std::regex attribute("\\b" + name + "\\s*=\\s*(?:\"([^\"]*)\"|'([^']*)')");
  if (!std::regex_search(attributes, m, attribute)) return std::nullopt;
  return m[1].matched ? m[1].str() : m[2].str();
}

}  // namespace

DeepZoomInfo ReadDeepZoomInfo(const std::string& dzi_path) {
  if (!fs::exists(dzi_path)) throw InputError(dzi_path + ": no such Deep Zoom image");
  const std::string xml = io::ReadTextFile(dzi_path);
  DeepZoomInfo d;
  const auto number = [&](const char* element, const char* name) {
    const std::optional<std::string> text = Attribute(xml, element, name);
    const std::optional<std::int64_t> v = text ? io::ParseInt64(*text) : std::nullopt;
    if (!v || *v < 0 || *v > (1 << 30))
      throw InputError(dzi_path + ": not a Deep Zoom image (no valid " + element + " " + name +
                       ")");
    return static_cast<int>(*v);
  };
  d.tile_px = number("Image", "TileSize");
  d.overlap = number("Image", "Overlap");
  d.width = number("Size", "Width");
  d.height = number("Size", "Height");
  const std::optional<std::string> format = Attribute(xml, "Image", "Format");
  if (!format || format->empty() || d.tile_px == 0 || d.width == 0 || d.height == 0)
    throw InputError(dzi_path + ": not a Deep Zoom image (Format, TileSize or Size missing)");
  d.format = *format;
  d.max_level = io::DeepZoomMaxLevel({d.width, d.height});
  const fs::path p(dzi_path);
  d.files_dir = (p.parent_path() / (p.stem().string() + "_files")).string();
  return d;
}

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

int LevelFor(const DeepZoomInfo& dzi, double zoom) {
  // Level L has 2^(L - max) level pixels per image pixel.
  const int level = dzi.max_level + static_cast<int>(std::ceil(std::log2(zoom) - 1e-9));
  return std::clamp(level, 0, dzi.max_level);
}

Eigen::AlignedBox2d TileImageRect(const DeepZoomInfo& dzi, const TileKey& key) {
  const Eigen::Vector2i size = dzi.LevelSize(key.level);
  const cv::Rect r =
      io::DeepZoomTileRect(key.col, key.row, {size.x(), size.y()}, dzi.tile_px, dzi.overlap);
  const double to_image = 1 / dzi.LevelScale(key.level);
  return {Eigen::Vector2d(r.x, r.y) * to_image, Eigen::Vector2d(r.br().x, r.br().y) * to_image};
}

std::vector<TileDraw> VisibleTiles(const DeepZoomInfo& dzi, const Viewport& view) {
  return VisibleTiles(dzi, view, LevelFor(dzi, view.zoom));
}

std::vector<TileDraw> VisibleTiles(const DeepZoomInfo& dzi, const Viewport& view, int level) {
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

void OrbitCamera::Frame(const WallGrid& wall) {
  const Eigen::Isometry3d world_from_chimney = wall.axis.ChimneyFromWorld().inverse();
  const double height = wall.v_max_m - wall.v_min_m;
  target = world_from_chimney * Eigen::Vector3d(0, 0, wall.v_min_m + height / 2);
  up = world_from_chimney.linear() * Eigen::Vector3d::UnitZ();
  distance_m = 0.6 * height / std::tan(fov_deg * M_PI / 360) + 2 * wall.axis.radius_m;
  far_m = 4 * distance_m;
  near_m = distance_m / 1000;
}

io::Mesh PreviewMesh(const io::Mesh& mesh, std::size_t max_faces, double* cell_m) {
  if (mesh.faces.size() <= max_faces) {
    if (cell_m != nullptr) *cell_m = 0;
    return mesh;
  }
  Eigen::AlignedBox3f box;
  for (const Eigen::Vector3f& v : mesh.vertices) box.extend(v);
  // Faces scale with the inverse square of the cell: start from that guess.
  double cell = box.sizes().maxCoeff() / 1000.0 *
                std::sqrt(static_cast<double>(mesh.faces.size()) / static_cast<double>(max_faces));
  const bool colour = mesh.colors.size() == mesh.vertices.size();
  for (;;) {
    std::unordered_map<std::int64_t, int> cluster;
    std::vector<int> of(mesh.vertices.size());
    std::vector<Eigen::Vector3d> sum;
    std::vector<Eigen::Vector3d> colour_sum;
    std::vector<int> count;
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      const Eigen::Vector3i c =
          ((mesh.vertices[i] - box.min()).cast<double>() / cell).array().floor().cast<int>();
      const std::int64_t key = (static_cast<std::int64_t>(c.x()) << 42) ^
                               (static_cast<std::int64_t>(c.y()) << 21) ^ c.z();
      const auto [it, added] = cluster.emplace(key, static_cast<int>(sum.size()));
      if (added) {
        sum.emplace_back(Eigen::Vector3d::Zero());
        colour_sum.emplace_back(Eigen::Vector3d::Zero());
        count.push_back(0);
      }
      of[i] = it->second;
      sum[static_cast<std::size_t>(it->second)] += mesh.vertices[i].cast<double>();
      if (colour) colour_sum[static_cast<std::size_t>(it->second)] += mesh.colors[i].cast<double>();
      ++count[static_cast<std::size_t>(it->second)];
    }
    io::Mesh out;
    for (const Eigen::Vector3i& f : mesh.faces) {
      const Eigen::Vector3i g(of[static_cast<std::size_t>(f[0])],
                              of[static_cast<std::size_t>(f[1])],
                              of[static_cast<std::size_t>(f[2])]);
      if (g[0] != g[1] && g[1] != g[2] && g[0] != g[2]) out.faces.push_back(g);
    }
    if (out.faces.size() > max_faces) {
      cell *= 1.3;
      continue;
    }
    for (std::size_t k = 0; k < sum.size(); ++k) {
      out.vertices.push_back((sum[k] / count[k]).cast<float>());
      if (colour)
        out.colors.push_back((colour_sum[k] / count[k]).array().round().cast<std::uint8_t>());
    }
    if (cell_m != nullptr) *cell_m = cell;
    return out;
  }
}

bool IsProjectDatabase(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[16] = {};
  in.read(magic, sizeof magic);
  return in && std::string(magic, sizeof magic) == std::string("SQLite format 3\0", 16);
}

std::vector<plan::DefectTarget> DefectTargets(const WallGrid& wall,
                                              const std::vector<io::DefectRecord>& defects) {
  std::vector<plan::DefectTarget> out;
  for (const io::DefectRecord& d : defects) {
    if (d.removed) continue;
    plan::DefectTarget t(static_cast<int>(d.id), wall.ChimneyPoint({d.u_m, d.v_m}));
    if (d.view_pose) {
      const auto& v = *d.view_pose;
      t.view_position_m = Eigen::Vector3d(v[0], v[1], v[2]);
      t.view_yaw_rad = v[3];
    }
    out.push_back(t);
  }
  return out;
}

std::unique_ptr<io::ProjectDatabase> OpenProject(const std::string& path) {
  if (!fs::exists(path))
    throw InputError(path + ": no such project (create it with `flue project " + path +
                     " --wall DIR`)");
  return std::make_unique<io::ProjectDatabase>(path);
}

WallGrid ProjectWall(const io::ProjectDatabase& db, const std::string& project_path) {
  const auto inputs = db.Inputs();
  if (!inputs.contains("wall"))
    throw InputError(project_path + ": the project names no wall (`flue project " + project_path +
                     " --wall DIR`)");
  return ReadWallGrid(inputs.at("wall"));
}

std::vector<plan::DefectTarget> DefectTargets(const std::string& project_path,
                                              const io::DefectFilter& filter) {
  const std::unique_ptr<io::ProjectDatabase> db = OpenProject(project_path);
  std::vector<io::DefectRecord> defects;
  for (const io::DefectRecord& d : db->Defects())
    if (filter.Matches(d)) defects.push_back(d);
  if (defects.empty())
    throw InputError(project_path + ": no defects of severity " +
                     std::to_string(filter.min_severity) + " or more to reinspect");
  return DefectTargets(ProjectWall(*db, project_path), defects);
}

}  // namespace flue::review
