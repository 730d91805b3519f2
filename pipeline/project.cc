#include "pipeline/project.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/error.h"

namespace flue::pipeline {
namespace fs = std::filesystem;

bool IsProjectDatabase(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[16] = {};
  in.read(magic, sizeof magic);
  return in && std::string(magic, sizeof magic) == std::string("SQLite format 3\0", 16);
}

std::vector<plan::DefectTarget> DefectTargets(const io::WallImageGrid& wall,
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

std::unique_ptr<io::ProjectDatabase> OpenProject(const std::string& path,
                                                 io::ProjectAccess access) {
  if (!fs::exists(path))
    throw InputError(path + ": no such project (create it with `flue project " + path +
                     " --wall DIR`)");
  return std::make_unique<io::ProjectDatabase>(path, access);
}

io::WallImageGrid ProjectWall(const io::ProjectDatabase& db, const std::string& project_path) {
  const auto inputs = db.Inputs();
  if (!inputs.contains("wall"))
    throw InputError(project_path + ": the project names no wall (`flue project " + project_path +
                     " --wall DIR`)");
  return io::ReadWallFile(inputs.at("wall"));
}

std::vector<plan::DefectTarget> DefectTargets(const std::string& project_path,
                                              const io::DefectFilter& filter) {
  const std::unique_ptr<io::ProjectDatabase> db =
      OpenProject(project_path, io::ProjectAccess::kReadOnly);
  std::vector<io::DefectRecord> defects;
  for (const io::DefectRecord& d : db->Defects())
    if (filter.Matches(d)) defects.push_back(d);
  if (defects.empty())
    throw InputError(project_path + ": no defects of severity " +
                     std::to_string(filter.min_severity) + " or more to reinspect");
  return DefectTargets(ProjectWall(*db, project_path), defects);
}

io::ChimneyGeometry ChimneyFromWall(const io::WallImageGrid& wall, io::ChimneySection section) {
  // A regular octagon of inradius 1: its mean distance from the centre over
  // the perimeter, (t/2 sqrt(1 + t^2) + asinh(t)/2) / t with t = tan(pi/8).
  const double t = std::tan(M_PI / 8);
  const double octagon_mean = (t / 2 * std::sqrt(1 + t * t) + std::asinh(t) / 2) / t;
  const double scale = section == io::ChimneySection::kOctagonal ? 1 / octagon_mean : 1.0;
  io::ChimneyGeometry c;
  c.section = section;
  c.height_m = wall.v_max_m;
  c.inradius_bottom_m = wall.axis.RadiusAt(0) * scale;
  c.inradius_top_m = wall.axis.RadiusAt(wall.v_max_m) * scale;
  return c;
}

}  // namespace flue::pipeline
