// flue simulate: a synthetic flight with ground truth.

#include <iostream>

#include "app/commands.h"
#include "io/error.h"
#include "simulation/chimney.h"
#include "simulation/floor_flight.h"
#include "simulation/simulator.h"

namespace flue::app {

void AddSimulateCommand(CLI::App& app, CommandContext& context) {
  auto options = std::make_shared<sim::SimulateOptions>();
  auto size = std::make_shared<std::string>("960x600");
  auto floor = std::make_shared<std::string>();
  auto descent = std::make_shared<bool>(false);
  std::string presets;
  for (const std::string& n : sim::PresetNames()) presets += (presets.empty() ? "" : ", ") + n;
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate a flight inside a chimney: stereo images, Kalibr calibration, onboard and true "
      "poses, ground-truth mesh, vignetting and defects.");
  cmd->add_option("--preset", options->preset, "Chimney: " + presets)->capture_default_str();
  cmd->add_option("--out", options->out_dir, "Output folder (new or empty)")->required();
  cmd->add_option("--seed", options->seed, "Random seed; the same seed gives the same files")
      ->capture_default_str();
  cmd->add_option("--frames", options->frames, "Stereo pairs (0: the whole helix up the section)")
      ->capture_default_str();
  cmd->add_option("--size", *size, "Image size WIDTHxHEIGHT (native 1920x1200)")
      ->capture_default_str();
  cmd->add_option("--rate", options->rate_hz, "Frame rate, Hz")->capture_default_str();
  cmd->add_option("--standoff", options->standoff_m, "Distance to the wall, m")
      ->capture_default_str();
  cmd->add_option("--speed", options->speed_mps, "Flight speed, m/s (0: preset's)")
      ->capture_default_str();
  cmd->add_option("--defects", options->defects, "Number of defects")->capture_default_str();
  cmd->add_option("--mesh-spacing", options->mesh_spacing_m, "Ground-truth mesh grid, m (0: none)")
      ->capture_default_str();
  cmd->add_option("--blur", options->blur_samples, "Motion-blur samples per frame (1: none)")
      ->capture_default_str();
  cmd->add_flag("--down-camera", options->down_camera,
                "Add cam2, a down-looking camera, and LED panels with tag36h11 AprilTags on the "
                "floor (ground truth in ground_truth/tags.json)");
  cmd->add_option("--tag-size", options->tag_size_m,
                  "Edge of the floor tags' black square, m (with --down-camera)")
      ->capture_default_str();
  cmd->add_option("--floor", *floor,
                  "Instead of the chimney flight: the down camera (cam2 alone, 752x480 unless "
                  "--size) over a landing floor, chimney or yard, hovering at 2 m with a slow "
                  "drift (ground truth in ground_truth/height and floor.json)");
  cmd->add_flag("--descent", *descent, "With --floor: descend from 4 m to 2 m first, then hover");
  cmd->add_flag("!--no-noise", options->noise, "Render without sensor noise");
  cmd->add_flag("!--no-led", options->led,
                "Uniform light instead of the drone's LED, so that only the lens vignetting "
                "darkens the corners (the ground truth for devignetting)");
  cmd->callback([options, size, floor, descent, cmd, &context] {
    if (!floor->empty()) {
      context.run = [options, size, floor, descent, cmd, &context] {
        sim::FloorFlightOptions f;
        f.scene.kind = sim::ParseFloorKind(*floor);
        f.seed = options->seed;
        f.out_dir = options->out_dir;
        f.frames = options->frames;
        f.rate_hz = options->rate_hz;
        f.noise = options->noise;
        if (*descent) f.start_height_m = 4.0;
        if (cmd->count("--size") > 0) ParseSize("--size", *size, f.width, f.height);
        f.progress = context.progress->Callback();
        const sim::FloorFlightSummary s = sim::SimulateFloorFlight(f);
        context.progress->Finish();
        std::cout << "wrote " << s.frames << " down-camera frames (" << s.duration_s
                  << " s) over a " << *floor << " floor to " << f.out_dir << "\n";
        return kExitOk;
      };
      return;
    }
    context.run = [options, size, &context] {
      ParseSize("--size", *size, options->width, options->height);
      options->progress = context.progress->Callback();
      const sim::SimulateSummary s = sim::Simulate(*options);
      context.progress->Finish();
      std::cout << "wrote " << s.stereo_pairs << " stereo pairs (" << s.duration_s << " s, "
                << s.path_length_m << " m of flight), " << s.defects << " defects, a "
                << s.mesh_faces << "-face ground-truth mesh to " << options->out_dir << "\n";
      return kExitOk;
    };
  });
}

}  // namespace flue::app
