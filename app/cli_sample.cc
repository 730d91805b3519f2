// flue sample --out DIR: write the small synthetic flight the demo runs on.

#include <iostream>

#include "app/commands.h"
#include "io/sample_flight.h"

namespace flue::app {

void AddSampleCommand(CLI::App& app, CommandContext& context) {
  auto options = std::make_shared<io::SampleFlightOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sample",
      "Write a small synthetic flight (ray-cast brick chimney, vertical stereo pair, Kalibr "
      "camchain, EuRoC poses) to try flue or test it.");
  cmd->add_option("--out", options->out_dir, "Output folder (new or empty)")->required();
  cmd->add_option("--pairs", options->stereo_pairs, "Stereo pairs")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--width", options->width, "Image width, px")->capture_default_str();
  cmd->add_option("--height", options->height, "Image height, px")->capture_default_str();
  cmd->add_option("--rate", options->rate_hz, "Frame rate, Hz")->capture_default_str();
  cmd->callback([options, &context] {
    context.run = [options, &context] {
      options->progress = context.progress->Callback();
      const io::SampleFlightSummary summary = io::WriteSampleFlight(*options);
      context.progress->Finish();
      std::cout << "wrote " << summary.images << " images and " << summary.poses << " poses ("
                << summary.duration_s << " s) to " << summary.out_dir << "\n";
      return kExitOk;
    };
  });
}

}  // namespace flue::app
