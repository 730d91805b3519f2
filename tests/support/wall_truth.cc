#include "tests/support/wall_truth.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "simulation/chimney.h"

namespace flue::io::testing {
namespace {
constexpr double kCell = 0.03;
}  // namespace

double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();  // vertex a
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();  // vertex b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();  // edge ab
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();  // vertex c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();  // edge ac
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)  // edge bc
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denominator = va + vb + vc;
  if (!(std::abs(denominator) > 0))
    return std::min({ap.norm(), bp.norm(), cp.norm()});                         // degenerate
  return (p - (a + ab * (vb / denominator) + ac * (vc / denominator))).norm();  // the face
}

WallAccuracy MockupWallAccuracy(const Mesh& mesh, const Eigen::Isometry3d& truth_from_mesh,
                                const StereoRig& rig,
                                const std::vector<Eigen::Isometry3d>& true_world_from_cam0,
                                double max_depth_m, std::vector<Eigen::Vector2d>* missed_theta_z) {
  return PresetWallAccuracy("mockup", mesh, truth_from_mesh, rig, true_world_from_cam0, max_depth_m,
                            missed_theta_z);
}

WallAccuracy PresetWallAccuracy(const std::string& preset, const Mesh& mesh,
                                const Eigen::Isometry3d& truth_from_mesh, const StereoRig& rig,
                                const std::vector<Eigen::Isometry3d>& true_world_from_cam0,
                                double max_depth_m, std::vector<Eigen::Vector2d>* missed_theta_z) {
  const sim::Chimney chimney(sim::PresetParams(preset), {});
  const double z_lo = chimney.params().z_min_m + 0.05, z_hi = chimney.params().z_max_m - 0.05;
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
  std::vector<Eigen::Vector3d> vertices;
  vertices.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices) {
    const Eigen::Vector3d p = truth_from_mesh * v.cast<double>();
    sum += std::abs(p.head<2>().norm() - true_radius(std::atan2(p.y(), p.x()), p.z()));
    cells[key(cell_of(p))].push_back(p);
    vertices.push_back(p);
  }
  // Each face in every cell its bounding box overlaps: a surface point within
  // kCell of a sample lies in one of the sample's 27 cells.
  std::unordered_map<std::int64_t, std::vector<std::size_t>> face_cells;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& face = mesh.faces[f];
    Eigen::Vector3i lo = cell_of(vertices[face[0]]), hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(cell_of(vertices[face[k]]));
      hi = hi.cwiseMax(cell_of(vertices[face[k]]));
    }
    if ((hi - lo).maxCoeff() > 8) continue;  // longer than 24 cm: not a wall facet
    for (int x = lo.x(); x <= hi.x(); ++x)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int z = lo.z(); z <= hi.z(); ++z) face_cells[key({x, y, z})].push_back(f);
  }
  out.mean_mm = 1000 * sum / static_cast<double>(std::max<std::size_t>(1, mesh.vertices.size()));
  std::vector<Eigen::Isometry3d> cam0_from_world;
  for (const Eigen::Isometry3d& w : true_world_from_cam0) cam0_from_world.push_back(w.inverse());
  std::size_t covered = 0, covered_at_vertices = 0;
  for (double z = z_lo; z < z_hi; z += 0.02)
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
      bool near_vertex = false, near_surface = false;
      const Eigen::Vector3i c0 = cell_of(p);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const std::int64_t k = key(c0 + Eigen::Vector3i(dx, dy, dz));
            if (const auto it = cells.find(k); it != cells.end() && !near_vertex)
              for (const Eigen::Vector3d& q : it->second)
                near_vertex = near_vertex || (q - p).norm() < kCell;
            if (const auto it = face_cells.find(k); it != face_cells.end() && !near_surface)
              for (const std::size_t f : it->second) {
                const auto& face = mesh.faces[f];
                near_surface =
                    near_surface || PointTriangleDistance(p, vertices[face[0]], vertices[face[1]],
                                                          vertices[face[2]]) < kCell;
                if (near_surface) break;
              }
          }
      near_surface = near_surface || near_vertex;  // a vertex of no face still counts
      covered += near_surface ? 1 : 0;
      covered_at_vertices += near_vertex ? 1 : 0;
      if (!near_surface && missed_theta_z != nullptr) missed_theta_z->emplace_back(theta, z);
    }
  const auto seen = static_cast<double>(std::max<std::size_t>(1, out.seen));
  out.completeness = static_cast<double>(covered) / seen;
  out.completeness_at_vertices = static_cast<double>(covered_at_vertices) / seen;
  return out;
}

WallImageGrid TiltedWallGrid() {
  WallImageGrid g;
  g.axis.base = {0.3, -0.2, 0.1};
  g.axis.axis = Eigen::Vector3d(0.05, -0.03, 1).normalized();
  g.axis.radius_m = 2.75;
  g.axis.taper = -0.0056;
  g.mm_per_px = 4;
  g.u_min_m = 0;
  g.v_min_m = 0;
  g.v_max_m = 12;
  g.width_px = static_cast<int>(2 * M_PI * 2.75 / 0.004);
  g.height_px = 3000;
  return g;
}

TruthAlignment AlignToTruth(const Trajectory& estimate, const Trajectory& truth,
                            const Eigen::Isometry3d& body_from_cam0) {
  std::vector<Eigen::Vector3d> from, to;
  TruthAlignment out;
  for (const StampedPose& p : estimate.poses()) {
    const PoseSample t = truth.At(p.t_ns, 1'000'000'000);
    if (t.status != PoseLookup::kOk) continue;
    from.push_back(p.world_from_body.translation());
    to.push_back(t.world_from_body.translation());
    out.true_world_from_cam0.push_back(t.world_from_body * body_from_cam0);
  }
  out.ate = recon::AbsoluteTrajectoryError(from, to);
  return out;
}

}  // namespace flue::io::testing
