// flue devignette: the vignetting of each camera of a flight, from a map of it.

#include <iostream>
#include <memory>

#include "app/commands.h"
#include "io/dataset.h"
#include "pipeline/devignette_job.h"

namespace flue::app {

void AddDevignetteCommand(CLI::App& app, CommandContext& context) {
  auto flight_dir = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  auto options = std::make_shared<pipeline::DevignetteOptions>();
  CLI::App* cmd = app.add_subcommand(
      "devignette",
      "Estimate each camera's vignetting (with the LED's fall-off across the image) from how "
      "the same map points look in different images: a thin-plate spline per colour channel, "
      "fitted robustly. Writes vignetting_camN.json, attenuation_camN.png, "
      "colour_distances.png and summary.json; --apply also writes the corrected flight.");
  cmd->add_option("FLIGHT", *flight_dir, "Flight folder (as `flue check` reads it)")->required();
  cmd->add_option("--model", options->model_dir,
                  "COLMAP text model of the flight whose image names are paths below FLIGHT, "
                  "e.g. the sparse/ folder `flue fast` writes")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", *out_dir, "Output folder")->required();
  cmd->add_flag("--apply", options->apply,
                "Also write the flight with corrected images to OUT/flight (same frames, "
                "poses and calibration), for texturing and for COLMAP");
  cmd->add_flag("--crop", options->crop,
                "With --apply: crop the images to the centre (1920x1200 -> 1775x1100, scaled), "
                "dropping the darkest corners; the calibration moves with the crop");
  cmd->add_option("--rounds", options->reference_rounds,
                  "Fits, each with the point references re-estimated from the last correction")
      ->capture_default_str();
  cmd->add_option("--patch", options->patch_fraction,
                  "Colour of an observation: mean of a square this wide, as a fraction of the "
                  "image width")
      ->capture_default_str();
  cmd->add_option("--points", options->max_points, "Map points used (evenly thinned)")
      ->capture_default_str();
  cmd->callback([=, &context] {
    context.run = [=, &context] {
      io::DatasetOptions d;
      d.root = *flight_dir;
      const io::Dataset flight = io::LoadDataset(d);
      options->progress = context.progress->Callback();
      const pipeline::FlightVignetting v = pipeline::Devignette(flight, *out_dir, *options);
      context.progress->Finish();
      const pipeline::DevignetteSummary& s = v.summary;
      for (const pipeline::CameraDevignetting& c : s.cameras) {
        std::cout << c.name << ": " << c.observations << " observations, darkest corner at "
                  << 100 * c.min_attenuation << " %";
        if (!c.fits[1].extrapolated.empty())
          std::cout << "; extrapolated in " << c.fits[1].extrapolated.size()
                    << " grid cells (see summary.json)";
        std::cout << "\n";
      }
      std::cout << s.points << " points; median colour distance " << s.median_distance_before
                << " -> " << s.median_distance_after;
      if (s.corrected_images > 0) std::cout << "; " << s.corrected_images << " corrected images";
      std::cout << "; wrote " << *out_dir << "/summary.json\n";
      return kExitOk;
    };
  });
}

}  // namespace flue::app
