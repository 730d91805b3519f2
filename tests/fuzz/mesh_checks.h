#pragma once

// The invariants of a mesh read without error: every face index names a vertex,
// colours and corner UVs match their counts; the streaming reader hands out
// what its counts say, in order (its face indices are the caller's to check,
// io/mesh.h: flue unwrap does).

#include "io/mesh.h"
#include "io/mesh_file.h"
#include "tests/fuzz/fuzz_files.h"

namespace flue::fuzz {

inline void CheckMesh(const io::Mesh& mesh) {
  const auto n = static_cast<long long>(mesh.vertices.size());
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) Require(f[k] >= 0 && f[k] < n, "face index names a vertex");
  }
  Require(mesh.colors.empty() || mesh.colors.size() == mesh.vertices.size(), "one colour a vertex");
  Require(mesh.corner_uv.empty() || mesh.corner_uv.size() == 3 * mesh.faces.size(),
          "three corner UVs a face");
}

inline void CheckMeshFile(const std::string& path) {
  ExpectOnlyFlueErrors([&] { CheckMesh(io::ReadMeshFile(path)); });
  ExpectOnlyFlueErrors([&] {
    const std::unique_ptr<io::MeshBlocks> blocks = io::OpenMeshFile(path);
    const io::PlyCounts counts = blocks->counts();
    std::size_t vertices = 0, faces = 0;
    blocks->ForEachVertexBlock([&](std::size_t first, const std::vector<Eigen::Vector3f>& v,
                                   const std::vector<io::MeshBlocks::Rgb>&) {
      Require(first == vertices, "vertex blocks in order");
      vertices += v.size();
    });
    blocks->ForEachFaceBlock([&](std::size_t first, const std::vector<Eigen::Vector3i>& f,
                                 const std::vector<Eigen::Vector2f>&) {
      Require(first == faces, "face blocks in order");
      faces += f.size();
    });
    Require(vertices == counts.vertices && faces == counts.faces, "blocks match the counts");
  });
}

}  // namespace flue::fuzz
