#pragma once

// The default mesher of the fast reconstruction: a chimney wall is a radial
// height field r(theta, z) over its fitted axis, so the surface is the wall
// grid's screened Poisson fit of the points' radial offsets (WallSurfaceFit: a sparse
// solve on a periodic 2D grid instead of an octree over the whole volume, as in
// pcl::Poisson), meshed node by node. Cells no point supports are trimmed, and
// the tube stays open: no caps. Shapes that are not a height field (a ladder
// standing off the wall) come out as the wall behind them.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/mesh.h"
#include "reconstruction/axis_fit.h"

namespace flue::recon {

struct HeightFieldMeshOptions {
  double cell_m = 0.03;  // grid spacing = mesh resolution
  // The surface follows shapes longer than about this: a cell, so that a
  // carved-out brick (6-8 cm high) shows (docs/tuning.md).
  double smoothing_m = 0.03;
  double robust_threshold_m = 0.03;  // points further from the surface do not shape it
  double min_support = 0.5;          // bilinear weight from points a node's 3 x 3 cells need
  bool cone = true;                  // fit a tapering axis
  double max_offset_m = 0.3;         // points further from the fitted axis surface are not wall
  bool section_profile = true;       // keep a polygonal section's corners (SectionProfile)
  std::string Check() const;
};

struct HeightFieldMeshSummary {
  io::ChimneyAxis axis;
  int grid_columns = 0, grid_rows = 0;
  std::size_t points = 0, outliers = 0;
  double seconds = 0;
  // Where the mesh sits on the grid (for a texture atlas laid out like it):
  // each vertex's node (column, row), each face's cell (its lower-left node);
  // face 2k is a cell's lower-left triangle, 2k + 1 its upper-right one.
  std::vector<Eigen::Vector2i> vertex_node, face_cell;
};

// `points` in the world frame, optional per-point colours (empty or one each).
// Faces face the axis (where the cameras were). Throws flue::InputError for
// fewer than 20 points or invalid options.
io::Mesh HeightFieldMesh(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Matrix<std::uint8_t, 3, 1>>& colours,
                         const HeightFieldMeshOptions& options,
                         HeightFieldMeshSummary* summary = nullptr);

}  // namespace flue::recon
