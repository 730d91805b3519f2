// flue elevation: the elevation map of the ground under a flight's down-looking camera.

#include <iostream>
#include <memory>

#include "app/commands.h"
#include "pipeline/elevation_job.h"

namespace flue::app {

void AddElevationCommand(CLI::App& app, CommandContext& context) {
  auto options = std::make_shared<pipeline::ElevationOptions>();
  CLI::App* cmd = app.add_subcommand(
      "elevation",
      "Map the ground under a down-looking camera, frame by frame as the vehicle would (Forster "
      "et al. 2015: a depth filter per 8 px block with REMODE's regularisation, a robot-centric "
      "elevation map with Gaussian cells). Writes height.tif, variance.tif, observations.tif, "
      "elevation.json (the input of `flue landing`), elevation.png, timings.csv, summary.json.");
  cmd->add_option("FLIGHT", options->flight_dir, "Flight folder (EuRoC layout, camchain.yaml)")
      ->required();
  cmd->add_option("--camera", options->camera, "The down-looking camera")->capture_default_str();
  cmd->add_option("--out", options->out_dir, "Output folder")->required();
  cmd->add_option(
      "--poses", options->poses,
      "The vehicle's poses world_from_body (EuRoC CSV or TUM; default FLIGHT/poses.csv)");
  cmd->add_option("--cells", options->mapper.map.cells, "Map window, cells on a side")
      ->capture_default_str();
  cmd->add_option("--frames-per-reference", options->mapper.max_frames,
                  "Depth-filter updates of one reference frame")
      ->capture_default_str();
  cmd->add_flag("--octree", options->mapper.octree,
                "Also the 2024 method's map: the points into a log-odds octree (2 cm leaves), "
                "resampled into DIR/octree");
  cmd->add_flag("!--no-regularization", options->mapper.regularize,
                "Fuse the converged seeds without the Huber-L1 smoothing");
  cmd->callback([options, &context] {
    context.run = [options, &context] {
      options->progress = context.progress->Callback();
      const pipeline::ElevationSummary s = pipeline::RunElevation(*options);
      context.progress->Finish();
      std::cout << s.frames << " frames (" << s.frames_without_pose << " without a pose), "
                << s.references << " reference frames, " << s.fused << " depth maps fused; "
                << s.measured_cells << " of " << s.cells << " cells of " << s.cell_m * 100
                << " cm measured; depth filter " << s.filter_ms_median << " ms a frame (max "
                << s.filter_ms_max << "), regularisation " << s.regularization_ms_median
                << " ms, elevation update " << s.elevation_ms_median << " ms; wrote "
                << options->out_dir << "\n";
      return kExitOk;
    };
  });
}

}  // namespace flue::app
