#include "reconstruction/unwrap.h"

#include <cmath>

#include "io/error.h"

namespace flue::recon {

UnwrappedMesh UnwrapMesh(const io::Mesh& mesh, const ChimneyAxis& axis) {
  if (mesh.vertices.empty() || mesh.faces.empty()) throw InputError("the mesh to unwrap is empty");
  const Eigen::Isometry3d chimney_from_world = axis.ChimneyFromWorld();
  UnwrappedMesh out;
  const std::size_t n = mesh.vertices.size();
  std::vector<double> theta(n), radius(n);
  out.uv.resize(n);
  out.radial_m.resize(n);
  out.source_vertex.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = chimney_from_world * mesh.vertices[i].cast<double>();
    double t = std::atan2(p.y(), p.x());
    if (t < 0) t += 2 * M_PI;
    theta[i] = t;
    radius[i] = axis.RadiusAt(p.z());
    out.uv[i] = {t * radius[i], p.z()};
    out.radial_m[i] = std::hypot(p.x(), p.y()) - radius[i];
    out.source_vertex[i] = static_cast<int>(i);
    out.height_m = std::max(out.height_m, p.z());
  }
  out.width_m = 2 * M_PI * axis.radius_m;
  // A copy of vertex i shifted by a whole turn (+1 or -1).
  auto shifted = [&](int i, int turns) {
    out.uv.emplace_back(out.uv[static_cast<std::size_t>(i)].x() +
                            turns * 2 * M_PI * radius[static_cast<std::size_t>(i)],
                        out.uv[static_cast<std::size_t>(i)].y());
    out.radial_m.push_back(out.radial_m[static_cast<std::size_t>(i)]);
    out.source_vertex.push_back(i);
    return static_cast<int>(out.uv.size() - 1);
  };
  for (const Eigen::Vector3i& f : mesh.faces) {
    const double lo = std::min({theta[f[0]], theta[f[1]], theta[f[2]]});
    const double hi = std::max({theta[f[0]], theta[f[1]], theta[f[2]]});
    if (hi - lo <= M_PI) {
      out.faces.push_back(f);
      continue;
    }
    // Across the seam: once with the small-theta corners a turn on, once with
    // the large-theta corners a turn back.
    ++out.seam_faces;
    Eigen::Vector3i ahead = f, behind = f;
    for (int k = 0; k < 3; ++k) {
      if (theta[f[k]] < M_PI) {
        ahead[k] = shifted(f[k], +1);
      } else {
        behind[k] = shifted(f[k], -1);
      }
    }
    out.faces.push_back(ahead);
    out.faces.push_back(behind);
  }
  return out;
}

}  // namespace flue::recon
