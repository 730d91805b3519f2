#include "io/wall_file.h"

#include <cmath>
#include <filesystem>

#include "io/error.h"
#include "io/json_file.h"
#include "io/text_lines.h"

namespace flue::io {
namespace fs = std::filesystem;

Eigen::Vector2d WallImageGrid::UvAt(const Eigen::Vector2d& image_px) const {
  return {u_min_m + image_px.x() * MetresPerPx(), v_max_m - image_px.y() * MetresPerPx()};
}

Eigen::Vector2d WallImageGrid::ImageAt(const Eigen::Vector2d& uv) const {
  return {(uv.x() - u_min_m) / MetresPerPx(), (v_max_m - uv.y()) / MetresPerPx()};
}

double WallImageGrid::ThetaDeg(const Eigen::Vector2d& uv) const {
  double t = std::fmod(uv.x() / axis.RadiusAt(uv.y()) * 180 / M_PI, 360.0);
  return t < 0 ? t + 360 : t;
}

Eigen::Vector3d WallImageGrid::ChimneyPoint(const Eigen::Vector2d& uv, double radial_m) const {
  const double r = axis.RadiusAt(uv.y());
  const double theta = uv.x() / r;
  return {(r + radial_m) * std::cos(theta), (r + radial_m) * std::sin(theta), uv.y()};
}

Eigen::Vector3d WallImageGrid::WorldPoint(const Eigen::Vector2d& uv, double radial_m) const {
  return axis.ChimneyFromWorld().inverse() * ChimneyPoint(uv, radial_m);
}

Eigen::Vector3d WallImageGrid::WorldInwardNormal(const Eigen::Vector2d& uv) const {
  const double theta = uv.x() / axis.RadiusAt(uv.y());
  // A cone's wall leans by the taper: its normal tilts along the axis.
  const Eigen::Vector3d n(-std::cos(theta), -std::sin(theta), axis.taper);
  return axis.ChimneyFromWorld().linear().transpose() * n.normalized();
}

namespace {

nlohmann::json AxisJson(const ChimneyAxis& axis) {
  const Eigen::Matrix3d world_from_chimney = axis.ChimneyFromWorld().rotation().transpose();
  const Eigen::Vector3d theta0 = world_from_chimney.col(0);
  return {{"base_m", {axis.base.x(), axis.base.y(), axis.base.z()}},
          {"direction", {axis.axis.x(), axis.axis.y(), axis.axis.z()}},
          {"radius_m", axis.radius_m},
          {"taper", axis.taper},
          {"height_m", axis.height_m},
          {"theta_origin_direction", {theta0.x(), theta0.y(), theta0.z()}}};
}

ChimneyAxis AxisFromJson(const nlohmann::json& a) {
  ChimneyAxis axis;
  for (int k = 0; k < 3; ++k) {
    axis.base[k] = a.at("base_m").at(k).get<double>();
    axis.axis[k] = a.at("direction").at(k).get<double>();
  }
  axis.axis.normalize();
  axis.radius_m = a.at("radius_m").get<double>();
  axis.taper = a.at("taper").get<double>();
  axis.height_m = a.at("height_m").get<double>();
  if (!(axis.radius_m > 0) || !axis.axis.allFinite()) throw InputError("bad axis");
  return axis;
}

nlohmann::json ParseWallJson(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path + ": no such file (a `flue unwrap` output folder?)");
  try {
    return nlohmann::json::parse(ReadTextFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not a flue wall.json (" + e.what() + ")");
  }
}

}  // namespace

ChimneyAxis ReadWallAxis(const std::string& wall_json) {
  const nlohmann::json j = ParseWallJson(wall_json);
  try {
    return AxisFromJson(j.at("axis"));
  } catch (const std::exception& e) {
    throw InputError(wall_json + ": not a flue wall.json with an axis (" + e.what() + ")");
  }
}

WallImageGrid ReadWallFile(const std::string& folder_or_json) {
  const fs::path given(folder_or_json);
  const fs::path json_path = fs::is_directory(given) ? given / "wall.json" : given;
  WallImageGrid g;
  g.folder = json_path.parent_path().string();
  g.axis = ReadWallAxis(json_path.string());
  const nlohmann::json j = ParseWallJson(json_path.string());
  try {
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

void WriteWallFile(const std::string& path, const WallImageGrid& grid, const nlohmann::json& layers,
                   const nlohmann::json& sections) {
  nlohmann::json j = sections.is_object() ? sections : nlohmann::json::object();
  j["format"] = "flue unwrapped wall 1";
  j["pixel_grid"] =
      "column x covers u in [u_min + x*s, u_min + (x+1)*s), row y covers v in "
      "(v_max - (y+1)*s, v_max - y*s], s = mm_per_px / 1000; u = theta * R(v) (arc length at the "
      "fitted radius, theta counter-clockwise seen from above from theta_origin_direction), v = "
      "height along the axis from its base";
  j["mm_per_px"] = grid.mm_per_px;
  j["width_px"] = grid.width_px;
  j["height_px"] = grid.height_px;
  j["u_min_m"] = grid.u_min_m;
  j["v_max_m"] = grid.v_max_m;
  j["v_min_m"] = grid.v_min_m;
  j["axis"] = AxisJson(grid.axis);
  j["layers"] = layers;
  j["deviation"]["false_colour_range_mm"] = grid.deviation_range_mm;
  WriteJsonFile(path, j);
}

}  // namespace flue::io
