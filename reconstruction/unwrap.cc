#include "reconstruction/unwrap.h"

#include <algorithm>
#include <cmath>

#include "io/error.h"

namespace flue::recon {

WallPoint UnwrapPoint(const Eigen::Isometry3d& chimney_from_world, const io::ChimneyAxis& axis,
                      const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = chimney_from_world * p;
  WallPoint w;
  w.theta = std::atan2(c.y(), c.x());
  if (w.theta < 0) w.theta += 2 * M_PI;
  w.v_m = c.z();
  w.radial_m = std::hypot(c.x(), c.y()) - axis.RadiusAt(c.z());
  return w;
}

int SeamCopies(const double (&theta)[3], int (&turns)[2][3]) {
  const double lo = std::min({theta[0], theta[1], theta[2]});
  const double hi = std::max({theta[0], theta[1], theta[2]});
  if (hi - lo <= M_PI) {
    for (int k = 0; k < 3; ++k) turns[0][k] = 0;
    return 1;
  }
  for (int k = 0; k < 3; ++k) {
    const bool small = theta[k] < M_PI;
    turns[0][k] = small ? 1 : 0;
    turns[1][k] = small ? 0 : -1;
  }
  return 2;
}

UnwrappedMesh UnwrapMesh(const io::Mesh& mesh, const io::ChimneyAxis& axis) {
  if (mesh.vertices.empty() || mesh.faces.empty()) throw InputError("the mesh to unwrap is empty");
  const Eigen::Isometry3d chimney_from_world = axis.ChimneyFromWorld();
  UnwrappedMesh out;
  const std::size_t n = mesh.vertices.size();
  std::vector<double> theta(n), radius(n);
  out.uv.resize(n);
  out.radial_m.resize(n);
  out.source_vertex.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const WallPoint w = UnwrapPoint(chimney_from_world, axis, mesh.vertices[i].cast<double>());
    theta[i] = w.theta;
    radius[i] = axis.RadiusAt(w.v_m);
    out.uv[i] = {w.theta * radius[i], w.v_m};
    out.radial_m[i] = w.radial_m;
    out.source_vertex[i] = static_cast<int>(i);
    out.height_m = std::max(out.height_m, w.v_m);
  }
  out.width_m = 2 * M_PI * axis.radius_m;
  // A copy of vertex i shifted by whole turns.
  auto shifted = [&](int i, int turns) {
    if (turns == 0) return i;
    out.uv.emplace_back(out.uv[static_cast<std::size_t>(i)].x() +
                            turns * 2 * M_PI * radius[static_cast<std::size_t>(i)],
                        out.uv[static_cast<std::size_t>(i)].y());
    out.radial_m.push_back(out.radial_m[static_cast<std::size_t>(i)]);
    out.source_vertex.push_back(i);
    return static_cast<int>(out.uv.size() - 1);
  };
  for (const Eigen::Vector3i& f : mesh.faces) {
    const double t[3] = {theta[f[0]], theta[f[1]], theta[f[2]]};
    int turns[2][3];
    const int copies = SeamCopies(t, turns);
    out.seam_faces += copies > 1 ? 1 : 0;
    for (int c = 0; c < copies; ++c)
      out.faces.emplace_back(shifted(f[0], turns[c][0]), shifted(f[1], turns[c][1]),
                             shifted(f[2], turns[c][2]));
  }
  return out;
}

}  // namespace flue::recon
