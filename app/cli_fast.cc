// flue fast: the on-site reconstruction of a recorded flight.

#include <chrono>
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "io/dataset.h"
#include "io/error.h"
#include "io/pose_file.h"
#include "io/stopwatch.h"
#include "pipeline/fast_job.h"

namespace flue::app {

void AddFastCommand(CLI::App& app, CommandContext& context) {
  auto flight_dir = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  auto truth_path = std::make_shared<std::string>();
  auto poses_path = std::make_shared<std::string>();
  auto options = std::make_shared<pipeline::FastJobOptions>();
  CLI::App* cmd = app.add_subcommand(
      "fast",
      "Fast on-site reconstruction: stereo keyframes, tracks with loop closures, Ceres bundle "
      "adjustment (poses and points, then intrinsics with the baseline fixed), the wall mesh and "
      "its texture. Writes the refined trajectory (TUM, EuRoC CSV), map points (PLY), the mesh "
      "(PLY; textured OBJ), a COLMAP sparse model and summary.json.");
  cmd->add_option("FLIGHT", *flight_dir, "Flight folder (as `flue check` reads it)")->required();
  cmd->add_option("--out", *out_dir, "Output folder")->required();
  cmd->add_option("--truth", *truth_path,
                  "True trajectory (EuRoC CSV or TUM) to report the ATE against, e.g. a "
                  "simulated flight's ground_truth/trajectory.csv (default: the flight's "
                  "mav0/state_groundtruth_estimate0/data.csv when it has one)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--poses", *poses_path,
                  "The prior: pose file, EuRoC CSV or TUM (default: the flight's poses.csv, "
                  "poses.tum or poses.txt; never its ground truth unless named here); \"none\": "
                  "track the flight by stereo + IMU instead, as when it has no pose file")
      ->check(CLI::ExistingFile | CLI::IsMember({"none"}));
  cmd->add_flag("!--no-imu", options->map.use_imu,
                "Without a pose file: track with the stereo pair alone (constant-velocity "
                "prediction, no IMU factors in the bundle adjustment)");
  cmd->add_option("--keyframe-distance", options->map.keyframe_translation_m,
                  "New keyframe after this much motion, m")
      ->capture_default_str();
  cmd->add_option("--keyframe-angle", options->map.keyframe_rotation_deg,
                  "... or this much turning, degrees")
      ->capture_default_str();
  cmd->add_flag("!--no-intrinsics", options->map.bundle.refine_intrinsics,
                "Skip the bundle adjustment pass that refines the cameras' intrinsics");
  cmd->add_flag("--cam1-tracks", options->map.tracks.cam1_observations,
                "Also follow tracks into the other keyframes' cam1 (experimental: better on the "
                "mock-up, worse on the industrial sample)");
  cmd->add_option("--stereo-level", options->map.features.sgbm_level,
                  "Semi-global matching at this pyramid level: 0 full size, 1 half (about 2.4x "
                  "faster stereo, the features still refined at full size; on the demo sample "
                  "ATE 0.92 -> 1.23 mm, mesh 4.5 -> 5.8 mm from the truth), 2 quarter")
      ->capture_default_str()
      ->check(CLI::Range(0, 2));
  cmd->add_option("--mesh-cell", options->mesh.cell_m, "Wall mesh resolution, m")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--mesh-smoothing", options->mesh.smoothing_m,
                  "The mesh follows shapes longer than this, m")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--texels-per-cell", options->texture.texels_per_cell,
                  "Texture atlas texels along a mesh cell")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_flag("!--no-devignette", options->devignette_texture,
                "Texture from the raw images (default: from images devignetted with the "
                "vignetting estimated from the map's own points, written to devignette/)");
  cmd->add_flag("!--no-level-seams", options->texture.level_seams,
                "No seam levelling (default: one gain per keyframe and channel so that the "
                "wall matches across every texture seam)");
  cmd->callback([=, &context] {
    context.run = [=, &context] {
      const auto start = std::chrono::steady_clock::now();
      io::DatasetOptions d;
      d.root = *flight_dir;
      d.poses_path = *poses_path;
      const io::Dataset flight = io::LoadDataset(d);
      if (!truth_path->empty()) {
        options->truth = io::ReadPoseFile(*truth_path);
        options->truth_file = *truth_path;
      } else if (!flight.ground_truth.empty()) {
        options->truth = flight.ground_truth;
        options->truth_file = flight.ground_truth_file;
      }
      options->progress = context.progress->Callback();
      const pipeline::FastJobSummary s = pipeline::RunFastJob(flight, *out_dir, *options);
      context.progress->Finish();
      const recon::FastMapSummary& map = s.map;
      for (const std::string& skipped : map.skipped) std::cout << "skipped " << skipped << "\n";
      std::cout << map.keyframes << " keyframes of " << map.pairs << " stereo pairs, " << s.tracks
                << " tracks, " << s.map_points << " map points, a " << s.mesh_faces
                << "-face mesh; reprojection rms " << map.bundle.inlier_rms_px << " px";
      std::cout << "; prior: " << map.prior;
      if (map.tracking)
        std::cout << " (" << map.tracking->tracked << " of " << map.tracking->pairs
                  << " pairs tracked)";
      if (s.refined_ate_m)
        std::cout << "; ATE prior " << 1000 * *s.onboard_ate_m << " mm, refined "
                  << 1000 * *s.refined_ate_m << " mm (truth " << s.truth_file << ")";
      std::cout << "; " << map.seconds_features + map.seconds_matching + map.seconds_bundle
                << " s (" << SecondsSince(start)
                << " s with loading, the mesh, texture and files); wrote " << *out_dir
                << "/summary.json\n";
      return kExitOk;
    };
  });
}

}  // namespace flue::app
