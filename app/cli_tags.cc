// flue tags: the AprilTag floor map of a flight's down-looking camera and its poses.

#include <iostream>
#include <memory>

#include "app/commands.h"
#include "pipeline/tags_job.h"

namespace flue::app {

void AddTagsCommand(CLI::App& app, CommandContext& context) {
  auto options = std::make_shared<pipeline::TagsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "tags",
      "Map the tag36h11 AprilTags on the floor seen by a down-looking camera (libapriltag "
      "detection, tag SLAM with a Ceres bundle adjustment) and give every frame that sees them "
      "a pose with covariance. Writes tags.json, camera_poses.csv (EuRoC, a source for `flue "
      "fuse`), camera_poses_cov.csv and summary.json.");
  cmd->add_option("FLIGHT", options->flight_dir, "Flight folder (EuRoC layout, camchain.yaml)")
      ->required();
  cmd->add_option("--camera", options->camera, "The down-looking camera")->capture_default_str();
  cmd->add_option("--out", options->out_dir, "Output folder")->required();
  cmd->add_option("--tag-size", options->map.tag_size_m, "Edge of the tags' black square, m")
      ->capture_default_str();
  cmd->add_option("--origin-tag", options->map.origin_tag,
                  "The tag that defines the map frame (-1: the lowest id seen)")
      ->capture_default_str();
  cmd->callback([options, &context] {
    context.run = [options, &context] {
      options->progress = context.progress->Callback();
      const pipeline::TagsSummary s = pipeline::RunTags(*options);
      context.progress->Finish();
      const recon::TagMapSummary& m = s.map;
      std::cout << m.tags << " tags mapped (origin " << m.origin_tag << ", " << m.keyframes
                << " keyframes, corner rms " << m.initial_rms_px << " -> " << m.final_rms_px
                << " px); " << m.frames_posed << " of " << m.frames << " frames posed, "
                << m.frames_with_tags << " with tags; wrote " << options->out_dir << "\n";
      if (!m.unplaced_tags.empty())
        std::cout << m.unplaced_tags.size()
                  << " tags detected but never placed (see summary.json)\n";
      return kExitOk;
    };
  });
}

}  // namespace flue::app
