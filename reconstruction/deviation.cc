#include "reconstruction/deviation.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "io/error.h"

namespace flue::recon {

std::string DeviationOptions::Check() const {
  if (iterations < 0) return "smoothing iterations must not be negative";
  if (!(lambda > 0 && lambda <= 1)) return "smoothing lambda must be in (0, 1]";
  return {};
}

std::vector<double> DeviationLayer(const io::Mesh& mesh, const std::vector<double>& radial_m,
                                   const DeviationOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (radial_m.size() != mesh.vertices.size()) {
    throw InputError("deviation layer: " + std::to_string(radial_m.size()) +
                     " radial offsets for " + std::to_string(mesh.vertices.size()) + " vertices");
  }
  // OpenMesh gives the one-ring of every vertex, also across the seam.
  using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;
  TriMesh m;
  std::vector<TriMesh::VertexHandle> handles;
  handles.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices)
    handles.push_back(m.add_vertex(TriMesh::Point(v.x(), v.y(), v.z())));
  for (const Eigen::Vector3i& f : mesh.faces)
    m.add_face(handles[f[0]], handles[f[1]], handles[f[2]]);
  std::vector<std::vector<int>> ring(mesh.vertices.size());
  for (const TriMesh::VertexHandle v : m.vertices()) {
    for (const TriMesh::VertexHandle w : m.vv_range(v))
      ring[static_cast<std::size_t>(v.idx())].push_back(w.idx());
  }
  std::vector<double> smooth = radial_m, next(radial_m.size());
  for (int it = 0; it < o.iterations; ++it) {
    for (std::size_t i = 0; i < smooth.size(); ++i) {
      if (ring[i].empty()) {
        next[i] = smooth[i];
        continue;
      }
      double mean = 0;
      for (const int j : ring[i]) mean += smooth[static_cast<std::size_t>(j)];
      mean /= static_cast<double>(ring[i].size());
      next[i] = (1 - o.lambda) * smooth[i] + o.lambda * mean;
    }
    smooth.swap(next);
  }
  std::vector<double> deviation(radial_m.size());
  for (std::size_t i = 0; i < deviation.size(); ++i) deviation[i] = radial_m[i] - smooth[i];
  return deviation;
}

}  // namespace flue::recon
