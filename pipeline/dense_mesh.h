#pragma once

// The dense job's default mesher (its flue_mesher stage): the fused dense
// points meshed by flue's height-field mesher (recon::HeightFieldMesh, the
// screened Poisson fit on the wall grid) at the points' own spacing, so that
// the deviation layer keeps the relief they carry (joints, cracks). COLMAP's
// poisson_mesher is the other choice (`flue dense --mesher poisson`).

#include <string>

#include "io/mesh.h"
#include "reconstruction/height_field_mesh.h"

namespace flue::pipeline {

struct DenseMeshOptions {
  // 5 mm cells and 5 mm of smoothing: the CPU stereo's fusion grid, so the
  // mesh keeps what the points carry. More smoothing trades completeness and
  // relief for a smaller mean error (docs/tuning.md): on the demo's dense
  // points 4.89 mm from the true wall at 5 mm, 4.63 at 1 cm, 4.34 at 2 cm
  // (COLMAP's Poisson at depth 11: 4.33 mm, 69 % complete against 95 %); on
  // the mock-up 1 cm took the mesh from 95.2 % to 94.5 % complete. The robust
  // threshold is tighter than the fast mesh's 3 cm: the dense points are good
  // to a few mm.
  recon::HeightFieldMeshOptions mesh = [] {
    recon::HeightFieldMeshOptions m;
    m.cell_m = 0.005;
    m.smoothing_m = 0.005;
    m.robust_threshold_m = 0.02;
    return m;
  }();
  std::string Check() const;
};

struct DenseMeshSummary {
  recon::HeightFieldMeshSummary mesh;
  std::size_t points = 0, vertices = 0, faces = 0;
  double seconds = 0;
};

// `cloud`'s vertices (and colours) meshed; its faces are ignored. Throws
// flue::InputError as recon::HeightFieldMesh does.
io::Mesh MeshDensePoints(const io::Mesh& cloud, const DenseMeshOptions& options,
                         DenseMeshSummary* summary = nullptr);

// The dense job's flue_mesher stage: `fused_ply` meshed into `mesh_ply`
// (written whole or not at all) and the stage's record into `record_json`
// (points, cell, smoothing, grid, outliers, vertices, faces, seconds).
DenseMeshSummary MeshDenseFile(const std::string& fused_ply, const std::string& mesh_ply,
                               const std::string& record_json, const DenseMeshOptions& options);

}  // namespace flue::pipeline
