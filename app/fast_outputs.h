#pragma once

// What `flue fast` leaves in its output folder:
//   trajectory.tum, trajectory.csv   refined world_from_body at the keyframes (TUM, EuRoC CSV)
//   map_points.ply                   every keyframe's stereo points, refined, coloured
//   mesh.ply                         the wall: height-field mesh of the dense stereo points
//   mesh_textured.obj, .mtl, .png    the same, textured (each triangle from its best keyframe)
//   sparse/                          COLMAP text model: refined cameras, keyframe images
//                                    (cam0 and cam1), tracks with their observations
//   summary.json                     per-stage times, counts, bundle passes, ATE if truth given

#include <optional>
#include <string>

#include "io/dataset.h"
#include "io/trajectory.h"
#include "reconstruction/fast_map.h"

namespace flue::app {

struct FastOutputSummary {
  std::size_t map_points = 0, mesh_vertices = 0, mesh_faces = 0, textured_faces = 0;
  std::optional<double> onboard_ate_m, refined_ate_m;  // with a true trajectory
};

// `truth`: the true trajectory when known (simulated flights), for the ATE.
// Throws flue::IoError when writing fails.
FastOutputSummary WriteFastOutputs(const std::string& out_dir, const io::Dataset& flight,
                                   const recon::FastMap& map,
                                   const std::optional<io::Trajectory>& truth,
                                   double seconds_total);

}  // namespace flue::app
