#include "pipeline/dense_mesh.h"

#include "io/stopwatch.h"

namespace flue::pipeline {

std::string DenseMeshOptions::Check() const { return mesh.Check(); }

io::Mesh MeshDensePoints(const io::Mesh& cloud, const DenseMeshOptions& o,
                         DenseMeshSummary* summary) {
  const auto start = SteadyClock::now();
  std::vector<Eigen::Vector3d> points;
  points.reserve(cloud.vertices.size());
  for (const Eigen::Vector3f& v : cloud.vertices) points.push_back(v.cast<double>());
  DenseMeshSummary local;
  DenseMeshSummary& s = summary != nullptr ? *summary : local;
  s = {};
  s.points = points.size();
  io::Mesh mesh = recon::HeightFieldMesh(points, cloud.colors, o.mesh, &s.mesh);
  s.seconds = SecondsSince(start);
  return mesh;
}

}  // namespace flue::pipeline
