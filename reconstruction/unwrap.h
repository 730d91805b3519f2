#pragma once

// Unwrapping a chimney mesh onto the plane of its wall (ARCHITECTURE.md):
// u = arc length in metres at the fitted radius from the seam at theta = 0,
// counter-clockwise seen from above; v = height along the axis. Triangles that
// cross the seam are emitted twice, once reaching past u = 0 and once past the
// far edge, so nothing smears across the image; a renderer clips both at the
// image borders.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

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
UnwrappedMesh UnwrapMesh(const io::Mesh& mesh, const io::ChimneyAxis& axis);

// One point of the wall in the chimney frame (`chimney_from_world` =
// axis.ChimneyFromWorld()): theta in [0, 2 pi), height, radial offset from the
// fitted surface (+ outward). u = theta * axis.RadiusAt(v_m).
struct WallPoint {
  double theta = 0, v_m = 0, radial_m = 0;
};
WallPoint UnwrapPoint(const Eigen::Isometry3d& chimney_from_world, const io::ChimneyAxis& axis,
                      const Eigen::Vector3d& p);

// How a face with its corners at `theta` is drawn: one copy, or two across the
// seam (the small-theta corners a turn on, then the large-theta ones a turn
// back). Fills `turns[copy][corner]` with whole turns to add; returns the copies.
int SeamCopies(const double (&theta)[3], int (&turns)[2][3]);

}  // namespace flue::recon
