// flue landing: the landing spot on an elevation map (Forster 2015 or the 2024 shift-box).

#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/commands.h"
#include "pipeline/elevation_job.h"
#include "pipeline/landing_job.h"

namespace flue::app {

void AddLandingCommand(CLI::App& app, CommandContext& context) {
  auto options = std::make_shared<pipeline::LandingJobOptions>();
  auto method = std::make_shared<std::string>("plane");
  auto elevation = std::make_shared<pipeline::ElevationOptions>();  // for a flight
  auto& l = options->landing;
  CLI::App* cmd = app.add_subcommand(
      "landing",
      "Choose where to land on an elevation map (`flue elevation`'s folder, or one float height "
      "TIFF), or on a flight's down-looking camera (mapped first as `flue elevation` does, into "
      "OUT/elevation): by default Forster 2015's search with each footprint's fitted plane "
      "(plane), or Forster 2015 itself (cost about the centre, distance transform) or the 2024 "
      "shift-box (RANSAC ground, flattest box). Writes landing.json, safe_mask.tif, cost.tif and "
      "landing.png; says \"no safe spot\" and why when there is none.");
  cmd->add_option("INPUT", options->input,
                  "Elevation map folder, HEIGHTMAP.tif, or a flight folder (EuRoC layout)")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--out", options->out_dir, "Output folder")->required();
  cmd->add_option("--radius", l.radius_m, "Vehicle footprint radius, m")->capture_default_str();
  cmd->add_option("--method", *method,
                  "forster (Forster et al. 2015), shiftbox (the 2024 shift-box) or plane "
                  "(Forster's search with each footprint's fitted plane: within the height "
                  "tolerance everywhere, no steeper than the slope limit)")
      ->capture_default_str();
  cmd->add_option("--cell", options->cell_m, "Cell size of a lone TIFF, m");
  cmd->add_option("--tolerance", l.height_tol_m, "Largest step from the landing plane, m")
      ->capture_default_str();
  cmd->add_option("--max-slope", l.max_slope_deg, "Steepest ground, deg")->capture_default_str();
  cmd->add_option("--max-sigma", l.max_sigma_m, "Cells less certain than this are unmeasured, m")
      ->capture_default_str();
  cmd->add_option("--landing-error", l.landing_error_m,
                  "How far from its target the vehicle may touch down, m")
      ->capture_default_str();
  cmd->add_option("--camera", elevation->camera, "With a flight: the down-looking camera")
      ->capture_default_str();
  cmd->add_option("--poses", elevation->poses,
                  "With a flight: its poses world_from_body (default FLIGHT/poses.csv)");
  cmd->callback([options, method, elevation, &context] {
    context.run = [options, method, elevation, &context] {
      options->landing.method = plan::ParseLandingMethod(*method);
      namespace fs = std::filesystem;
      if (fs::is_directory(options->input) && fs::is_directory(fs::path(options->input) / "mav0")) {
        elevation->flight_dir = options->input;
        elevation->out_dir = (fs::path(options->out_dir) / "elevation").string();
        elevation->progress = context.progress->Callback();
        const pipeline::ElevationSummary e = pipeline::RunElevation(*elevation);
        context.progress->Finish();
        std::printf(
            "elevation: %d frames, %d depth maps fused, %zu of %zu cells measured; wrote %s\n",
            e.frames, e.fused, e.measured_cells, e.cells, elevation->out_dir.c_str());
        options->input = elevation->out_dir;
      }
      const plan::LandingResult r = pipeline::RunLanding(*options);
      if (r.found) {
        std::printf(
            "landing spot (%s): x %.3f y %.3f z %.3f m, cost %.3g, clearance %.2f m; "
            "%zu of %zu usable cells safe; %.2f ms; wrote %s\n",
            plan::LandingMethodName(r.method).c_str(), r.spot_m.x(), r.spot_m.y(), r.spot_m.z(),
            r.cost, r.clearance_m, r.safe_cells, r.usable_cells, 1e3 * r.seconds,
            options->out_dir.c_str());
      } else {
        std::printf("no safe spot (%s): %s; wrote %s\n", plan::LandingMethodName(r.method).c_str(),
                    r.reason.c_str(), options->out_dir.c_str());
      }
      return kExitOk;
    };
  });
}

}  // namespace flue::app
