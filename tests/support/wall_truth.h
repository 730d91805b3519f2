#pragma once

// Accuracy of a reconstructed mesh of a simulated chimney (the mock-up, or any
// preset) against its true wall (the simulator's chimney, relief included, the
// defects not), as the issues define it:
//   mean distance: mean over the mesh's vertices of the radial distance to
//                  the true wall, millimetres;
//   completeness:  of the true wall points that some given stereo pair saw (in
//                  both images, nearer than `max_depth_m`), the fraction within
//                  3 cm of the mesh's surface (its nearest triangle);
//   completeness_at_vertices: the fraction within 3 cm of a mesh vertex, which
//                  is stricter for a coarse mesh (between the vertices of a 3 cm
//                  grid the surface is up to 2.1 cm from any of them).

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/mesh.h"
#include "io/stereo_rig.h"
#include "io/trajectory.h"
#include "io/wall_file.h"
#include "reconstruction/trajectory_error.h"

namespace flue::io::testing {

struct WallAccuracy {
  double mean_mm = 0;
  double completeness = 0;
  double completeness_at_vertices = 0;
  std::size_t seen = 0;  // true wall samples seen by a pair
};

// `truth_from_mesh` maps mesh coordinates into the simulator's frame;
// `true_world_from_cam0` are the true poses of the pairs that saw the wall.
WallAccuracy MockupWallAccuracy(const Mesh& mesh, const Eigen::Isometry3d& truth_from_mesh,
                                const StereoRig& rig,
                                const std::vector<Eigen::Isometry3d>& true_world_from_cam0,
                                double max_depth_m = 2.5,
                                std::vector<Eigen::Vector2d>* missed_theta_z = nullptr);
// The same for the chimney of `preset` ("mockup", "industrial", "white"), over
// its whole simulated height.
WallAccuracy PresetWallAccuracy(const std::string& preset, const Mesh& mesh,
                                const Eigen::Isometry3d& truth_from_mesh, const StereoRig& rig,
                                const std::vector<Eigen::Isometry3d>& true_world_from_cam0,
                                double max_depth_m = 2.5,
                                std::vector<Eigen::Vector2d>* missed_theta_z = nullptr);

// Distance from `p` to triangle (a, b, c), the closest point found as in
// Ericson, "Real-Time Collision Detection", 5.1.5 (by the Voronoi regions of
// the vertices and edges). Exposed for its test.
double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// A wall image grid on a tilted, tapering axis away from the origin (2.75 m,
// 4 mm a pixel, 12 m high): every frame change shows.
WallImageGrid TiltedWallGrid();

// `estimate`'s poses aligned onto the simulator's `truth` (Horn over the poses
// with a true pose within 1 s, no scale), with the true cam0 poses at those
// times: how the tools and tests score a mesh made in the estimate's frame
// (ate.truth_from_estimate maps it into the truth's).
struct TruthAlignment {
  recon::TrajectoryError ate;
  std::vector<Eigen::Isometry3d> true_world_from_cam0;
};
TruthAlignment AlignToTruth(const Trajectory& estimate, const Trajectory& truth,
                            const Eigen::Isometry3d& body_from_cam0);

}  // namespace flue::io::testing
