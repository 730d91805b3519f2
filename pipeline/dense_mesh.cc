#include "pipeline/dense_mesh.h"

#include <filesystem>

#include "io/error.h"
#include "io/json_file.h"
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
  s.vertices = mesh.vertices.size();
  s.faces = mesh.faces.size();
  s.seconds = SecondsSince(start);
  return mesh;
}

DenseMeshSummary MeshDenseFile(const std::string& fused_ply, const std::string& mesh_ply,
                               const std::string& record_json, const DenseMeshOptions& o) {
  DenseMeshSummary m;
  const io::Mesh mesh = MeshDensePoints(io::ReadPly(fused_ply), o, &m);
  io::WritePly(mesh_ply + ".tmp", mesh);
  std::error_code ec;
  std::filesystem::rename(mesh_ply + ".tmp", mesh_ply, ec);
  if (ec) throw IoError(mesh_ply + ": cannot write: " + ec.message());
  io::WriteJsonFile(record_json, {{"points", m.points},
                                  {"cell_m", o.mesh.cell_m},
                                  {"smoothing_m", o.mesh.smoothing_m},
                                  {"grid", {m.mesh.grid_columns, m.mesh.grid_rows}},
                                  {"outliers", m.mesh.outliers},
                                  {"vertices", m.vertices},
                                  {"faces", m.faces},
                                  {"seconds", m.seconds}});
  return m;
}

}  // namespace flue::pipeline
