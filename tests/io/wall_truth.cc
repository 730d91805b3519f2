#include "wall_truth.h"

#include <cmath>
#include <unordered_map>

#include "simulation/chimney.h"

namespace flue::io::testing {
namespace {
constexpr double kCell = 0.03;
}  // namespace

WallAccuracy MockupWallAccuracy(const Mesh& mesh, const Eigen::Isometry3d& truth_from_mesh,
                                const StereoRig& rig,
                                const std::vector<Eigen::Isometry3d>& true_world_from_cam0,
                                double max_depth_m, std::vector<Eigen::Vector2d>* missed_theta_z) {
  const sim::Chimney chimney(sim::PresetParams("mockup"), {});
  const auto true_radius = [&](double theta, double z) {
    return chimney.PointAt(theta, z).head<2>().norm() + chimney.Surface(theta, z).depth_m;
  };
  const auto key = [](const Eigen::Vector3i& c) {
    return (static_cast<std::int64_t>(c.x()) * 73856093) ^
           (static_cast<std::int64_t>(c.y()) * 19349663) ^
           (static_cast<std::int64_t>(c.z()) * 83492791);
  };
  const auto cell_of = [](const Eigen::Vector3d& p) -> Eigen::Vector3i {
    const Eigen::Vector3d c = (p / kCell).array().floor();
    return c.cast<int>();
  };
  std::unordered_map<std::int64_t, std::vector<Eigen::Vector3d>> cells;
  WallAccuracy out;
  double sum = 0;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    const Eigen::Vector3d p = truth_from_mesh * v.cast<double>();
    sum += std::abs(p.head<2>().norm() - true_radius(std::atan2(p.y(), p.x()), p.z()));
    cells[key(cell_of(p))].push_back(p);
  }
  out.mean_mm = 1000 * sum / static_cast<double>(std::max<std::size_t>(1, mesh.vertices.size()));
  std::vector<Eigen::Isometry3d> cam0_from_world;
  for (const Eigen::Isometry3d& w : true_world_from_cam0) cam0_from_world.push_back(w.inverse());
  std::size_t covered = 0;
  for (double z = 0.05; z < 4.35; z += 0.02)
    for (double theta = 0; theta < 2 * M_PI; theta += 0.01) {
      Eigen::Vector3d p = chimney.PointAt(theta, z);
      p.head<2>() *= 1 + chimney.Surface(theta, z).depth_m / p.head<2>().norm();
      bool visible = false;
      for (const Eigen::Isometry3d& c : cam0_from_world) {
        const Eigen::Vector3d q = c * p, q1 = rig.cam1_from_cam0 * q;
        const auto px = q.z() > 0 ? rig.cam0.Project(q) : std::nullopt;
        const auto px1 = q1.z() > 0 ? rig.cam1.Project(q1) : std::nullopt;
        if (px && px1 && rig.cam0.Contains(*px) && rig.cam1.Contains(*px1) && q.z() < max_depth_m) {
          visible = true;
          break;
        }
      }
      if (!visible) continue;
      ++out.seen;
      bool near = false;
      const Eigen::Vector3i c0 = cell_of(p);
      for (int dx = -1; dx <= 1 && !near; ++dx)
        for (int dy = -1; dy <= 1 && !near; ++dy)
          for (int dz = -1; dz <= 1 && !near; ++dz) {
            const auto it = cells.find(key(c0 + Eigen::Vector3i(dx, dy, dz)));
            if (it == cells.end()) continue;
            for (const Eigen::Vector3d& q : it->second) near = near || (q - p).norm() < kCell;
          }
      covered += near ? 1 : 0;
      if (!near && missed_theta_z != nullptr) missed_theta_z->emplace_back(theta, z);
    }
  out.completeness =
      static_cast<double>(covered) / static_cast<double>(std::max<std::size_t>(1, out.seen));
  return out;
}

}  // namespace flue::io::testing
