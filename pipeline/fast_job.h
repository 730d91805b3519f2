#pragma once

// `flue fast`: the on-site reconstruction of a recorded flight, as a job.
// BuildFastModel computes (the map: keyframes, tracks, bundle adjustment; the
// wall mesh; its texture; the ATE against a true trajectory) and
// WriteFastOutputs only writes:
//   trajectory.tum, trajectory.csv   refined world_from_body at the keyframes (TUM, EuRoC CSV)
//   map_points.ply                   every keyframe's stereo points, refined, coloured
//   mesh.ply                         the wall: height-field mesh of the dense stereo points
//   mesh_textured.obj, .mtl, .png    the same, textured (each triangle from its best keyframe)
//   sparse/                          COLMAP text model: refined cameras, keyframe images
//                                    (cam0 and cam1), tracks with their observations
//   devignette/                      the vignetting the texture was corrected with
//                                    (as `flue devignette` writes it)
//   summary.json                     ToJson(FastJobSummary)

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "io/progress.h"
#include "io/trajectory.h"
#include "pipeline/devignette_job.h"
#include "reconstruction/fast_map.h"
#include "reconstruction/height_field_mesh.h"
#include "reconstruction/texture.h"

namespace flue::pipeline {

struct FastJobOptions {
  recon::FastMapOptions map;           // keyframes, stereo, tracks, bundle adjustment
  recon::HeightFieldMeshOptions mesh;  // the wall mesh (3 cm cells)
  recon::TextureOptions texture;       // the atlas
  // The texture from devignetted images: the vignetting of cam0 estimated
  // from the map's own points (as `flue devignette` does from sparse/) before
  // the atlas is filled; its files in devignette/. Where the estimate fails
  // (too few points) the raw images are used and summary.json says why.
  bool devignette_texture = true;
  DevignetteOptions devignette;
  std::optional<io::Trajectory> truth;  // the true trajectory when known, for the ATE
  std::string truth_file;               // where `truth` came from, for summary.json
  // Stages "keyframes", "matching", "bundle adjustment" (the map's), then
  // "mesh", "texture", "files"; false cancels (flue::Cancelled).
  ProgressCallback progress;
  std::string Check() const;
};

struct FastJobSummary {
  recon::FastMapSummary map;  // stereo pairs, keyframes, links, bundle passes, stage times
  std::size_t tracks = 0, map_points = 0;
  std::vector<io::Camera> refined_cameras;  // cam0, cam1
  recon::HeightFieldMeshSummary mesh;       // its per-vertex layout cleared
  std::size_t mesh_vertices = 0, mesh_faces = 0, textured_faces = 0;
  int atlas_width_px = 0, atlas_height_px = 0;
  // Seam levelling (recon::TextureOptions::level_seams): samples, the median
  // relative colour step across seams before and after.
  std::size_t seam_samples = 0;
  double seam_step_before = 0, seam_step_after = 0;
  bool texture_devignetted = false;
  std::string devignette_problem;  // why the texture is from raw images, when asked otherwise
  double colour_distance_before = 0, colour_distance_after = 0;  // devignetting, median
  std::optional<double> onboard_ate_m, refined_ate_m;            // with a true trajectory
  std::string poses_file, truth_file;  // the prior's and the truth's files; empty: none
  // The texture's devignetting, choice and atlas; the whole job (map, mesh, texture; with
  // RunFastJob until the files are written, loading the flight not counted).
  double seconds_texture = 0, seconds_total = 0;
};

// summary.json.
nlohmann::json ToJson(const FastJobSummary& summary);

struct FastModel {
  recon::FastMap map;
  io::Mesh mesh;
  recon::HeightFieldMeshSummary mesh_layout;  // where each vertex and face sits on the grid
  recon::TexturedWall texture;
  FastJobSummary summary;
  std::optional<FlightVignetting> vignetting;  // with devignette_texture
};

// The map, then the mesh, texture and ATE. Throws flue::InputError for bad
// options or a flight the map cannot be built from (recon::BuildFastMap),
// flue::Cancelled from progress.
FastModel BuildFastModel(const io::Dataset& flight, const FastJobOptions& options);
// The mesh, texture and ATE of a map already built (benchmarks, tests).
FastModel FinishFastModel(const io::Dataset& flight, recon::FastMap map,
                          const FastJobOptions& options);

// Writes the files above into `out_dir` (created). flue::IoError when writing fails.
void WriteFastOutputs(const std::string& out_dir, const io::Dataset& flight,
                      const FastModel& model);

// Both, the job `flue fast` runs.
FastJobSummary RunFastJob(const io::Dataset& flight, const std::string& out_dir,
                          const FastJobOptions& options);

}  // namespace flue::pipeline
