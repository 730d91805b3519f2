// flue dense: the off-site dense reconstruction (COLMAP with known poses).

#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include "app/commands.h"
#include "io/dataset.h"
#include "io/error.h"
#include "pipeline/dense_job.h"

namespace flue::app {

void AddDenseCommand(CLI::App& app, CommandContext& context) {
  auto flight_dir = std::make_shared<std::string>();
  auto workspace = std::make_shared<std::string>();
  auto poses = std::make_shared<std::string>();
  auto options = std::make_shared<pipeline::DenseJobOptions>();
  std::string stages;
  for (const std::string& n :
       pipeline::DenseStageNames(true, false, pipeline::DenseMesher::kPoisson))
    stages += (stages.empty() ? "" : ", ") + n;
  stages +=
      "; with --from-fast: fast_model instead of the four COLMAP sparse stages; with "
      "--mesher flue (the default): flue_mesher instead of poisson_mesher";
  CLI::App* cmd = app.add_subcommand(
      "dense",
      "Dense reconstruction in a COLMAP workspace with the flight's known poses: export, "
      "feature_extractor, matcher, point_triangulator, bundle_adjuster, image_undistorter, then "
      "patch_match_stereo + stereo_fusion where COLMAP has CUDA, else flue's CPU stereo "
      "(cpu_stereo), flue_mesher (or poisson_mesher), import. Given flue fast's output "
      "(--from-fast), the four sparse stages are replaced by its map (fast_model) and its "
      "refined poses are used. Resumable: a rerun continues at the first stage "
      "not completed; each COLMAP stage logs to WORKSPACE/logs/STAGE.log. Give it the "
      "devignetted, cropped flight (`flue devignette --apply --crop`) and the refined poses "
      "(`flue fast`'s trajectory.tum), or --from-fast.");
  cmd->add_option("FLIGHT", *flight_dir, "Flight folder (as `flue check` reads it)")->required();
  cmd->add_option("--out", *workspace, "Workspace folder (created; reused to resume)")->required();
  cmd->add_option("--poses", *poses,
                  "Known poses (world_from_body, EuRoC CSV or TUM), e.g. `flue fast`'s "
                  "trajectory.tum; default the flight's own")
      ->check(CLI::ExistingFile);
  cmd->add_option("--from-fast", options->from_fast,
                  "flue fast's output folder: its map (sparse/) replaces COLMAP's sparse stages "
                  "and its trajectory.tum gives the poses (not with --poses)")
      ->check(CLI::ExistingDirectory);
  const std::map<std::string, pipeline::DenseMesher> meshers = {
      {"flue", pipeline::DenseMesher::kFlue}, {"poisson", pipeline::DenseMesher::kPoisson}};
  cmd->add_option("--mesher", options->mesher,
                  "flue (flue's height-field mesher on the wall grid, dense/meshed-flue.ply) or "
                  "poisson (COLMAP's poisson_mesher, dense/meshed-poisson.ply)")
      ->transform(CLI::CheckedTransformer(meshers, CLI::ignore_case))
      ->option_text("flue|poisson (default flue)");
  cmd->add_option("--mesh-cell", options->mesh.mesh.cell_m, "flue_mesher: grid cell, m")
      ->capture_default_str();
  cmd->add_option("--mesh-smoothing", options->mesh.mesh.smoothing_m,
                  "flue_mesher: shapes smaller than about this are smoothed, m")
      ->capture_default_str();
  cmd->add_option("--project", options->project_db,
                  "Project database (SQLite, created if missing) that records the job, its "
                  "stages and logs; `flue jobs` lists them");
  cmd->add_option("--from", options->from, "Rerun from this stage (" + stages + ")");
  cmd->add_option("--until", options->until, "Stop after this stage");
  cmd->add_option("--every", options->every_nth, "Export every Nth stereo pair")
      ->capture_default_str();
  cmd->add_option("--sift-features", options->sift_features,
                  "feature_extractor: at most this many SIFT features per image")
      ->capture_default_str();
  cmd->add_option("--pairs-per-image", options->max_pairs_per_image,
                  "Matcher: each image is matched with at most this many overlapping ones")
      ->capture_default_str();
  cmd->add_option("--colmap", options->colmap, "The COLMAP program")->capture_default_str();
  const std::map<std::string, pipeline::DenseBackend> backends = {
      {"auto", pipeline::DenseBackend::kAuto},
      {"colmap", pipeline::DenseBackend::kColmap},
      {"cpu", pipeline::DenseBackend::kCpu}};
  cmd->add_option("--backend", options->backend,
                  "Dense stereo: colmap (patch_match_stereo, needs CUDA), cpu (flue's SGBM "
                  "stereo with the known poses), auto (colmap when it has CUDA)")
      ->transform(CLI::CheckedTransformer(backends, CLI::ignore_case))
      ->option_text("auto|colmap|cpu (default auto)");
  cmd->add_option("--bands", options->bands,
                  "Split the flight into this many bands of camera height, each a complete job "
                  "in WORKSPACE/band_K, merged at the end (see docs/dense_cluster.md)")
      ->capture_default_str();
  cmd->add_option("--band", options->band,
                  "Run only band K (1..N; one task of a cluster job array); the merge runs "
                  "when every band is done")
      ->capture_default_str();
  cmd->add_option("--band-overlap", options->band_overlap_m,
                  "Bands share the views this far above and below their limits, m")
      ->capture_default_str();
  cmd->add_option("--threads", options->threads, "Threads for COLMAP and the CPU path")
      ->capture_default_str();
  cmd->add_option("--poisson-depth", options->poisson_depth, "COLMAP PoissonMeshing.depth")
      ->capture_default_str();
  cmd->add_option("--poisson-trim", options->poisson_trim, "COLMAP PoissonMeshing.trim")
      ->capture_default_str();
  cmd->add_option("--cpu-every", options->cpu_every_nth,
                  "CPU path: use every Nth stereo pair of the flight")
      ->capture_default_str();
  cmd->add_option("--voxel", options->fusion.voxel_m,
                  "CPU path: fused points on a grid this fine, m (0: every pixel)")
      ->capture_default_str();
  cmd->add_option("--stride", options->fusion.stride_px, "CPU path: every n-th depth pixel")
      ->capture_default_str();
  cmd->add_option("--uniqueness", options->fusion.stereo.sgbm_uniqueness,
                  "CPU path: SGBM uniqueness margin, %")
      ->capture_default_str();
  cmd->add_option("--speckle", options->fusion.stereo.sgbm_speckle_px,
                  "CPU path: SGBM drops speckles smaller than this, px (0: off)")
      ->capture_default_str();
  cmd->add_option("--max-depth", options->fusion.stereo.max_depth_m,
                  "CPU path: no depth beyond this, m")
      ->capture_default_str();
  cmd->add_option("--neighbours", options->fusion.neighbours,
                  "CPU path: pairs either side that check a depth")
      ->capture_default_str();
  cmd->add_option("--consistent", options->fusion.min_consistent,
                  "CPU path: how many of them must agree")
      ->capture_default_str();
  cmd->add_option("--depth-error", options->fusion.max_relative_error,
                  "CPU path: agreement, relative depth difference")
      ->capture_default_str();
  cmd->callback([=, &context] {
    context.run = [=, &context] {
      io::DatasetOptions d;
      d.root = *flight_dir;
      d.poses_path = *poses;
      if (!options->from_fast.empty()) {
        if (!poses->empty())
          throw InputError("--poses and --from-fast: the fast map's poses are its own (" +
                           options->from_fast + "/trajectory.tum); give one of them");
        for (const char* f : {"/trajectory.tum", "/sparse/points3D.txt"})
          if (!std::filesystem::exists(options->from_fast + f))
            throw InputError(options->from_fast + ": not a flue fast output (no " +
                             std::string(f + 1) + ")");
        d.poses_path = options->from_fast + "/trajectory.tum";
      }
      const io::Dataset flight = io::LoadDataset(d);
      options->progress = context.progress->Callback();
      options->on_stage = [&context](const std::string& line) {
        context.progress->Finish();
        std::cerr << line << "\n";
      };
      const pipeline::DenseJobSummary s = pipeline::RunDenseJob(flight, *workspace, *options);
      context.progress->Finish();
      std::cout << "COLMAP " << (s.cuda ? "with" : "without")
                << " CUDA; dense stereo: " << s.backend << "\n";
      for (const pipeline::DenseStageRecord& r : s.stages)
        std::cout << "  " << r.name << ": " << (r.ran ? "ran" : "done before") << ", " << r.seconds
                  << " s" << (r.log.empty() ? "" : " (" + r.log + ")") << "\n";
      if (!s.summary_path.empty()) std::cout << "wrote " << s.summary_path << "\n";
      return kExitOk;
    };
  });
}

}  // namespace flue::app
