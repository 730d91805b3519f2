#pragma once

// Unwrapping a chimney mesh onto the plane of its wall (ARCHITECTURE.md):
// u = arc length in metres at the fitted radius from the seam at theta = 0,
// counter-clockwise seen from above; v = height along the axis. Triangles that
// cross the seam are emitted twice, once reaching past u = 0 and once past the
// far edge, so nothing smears across the image; a renderer clips both at the
// image borders.

#include <vector>

#include <Eigen/Core>

#include "io/mesh.h"
#include "reconstruction/axis_fit.h"

namespace flue::recon {

struct UnwrappedMesh {
  std::vector<Eigen::Vector2d> uv;     // per output vertex, metres
  std::vector<double> radial_m;        // distance from the axis minus the fitted radius, + outward
  std::vector<int> source_vertex;      // the input vertex each output vertex copies
  std::vector<Eigen::Vector3i> faces;  // into uv
  std::size_t seam_faces = 0;          // input faces that crossed the seam
  double width_m = 0;                  // circumference at the base (u range of the wall)
  double height_m = 0;
};

// The mesh in the fit's input frame. Throws flue::InputError for an empty mesh.
UnwrappedMesh UnwrapMesh(const io::Mesh& mesh, const ChimneyAxis& axis);

}  // namespace flue::recon
