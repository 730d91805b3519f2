// flue check FLIGHT: validate and summarise a recording.

#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "io/camera.h"
#include "io/flight_check.h"
#include "io/frame_index.h"
#include "io/text_lines.h"

namespace flue::app {

namespace {

struct CheckArgs {
  io::FlightCheckOptions options;
  bool json = false;
  bool strict = false;
  bool skip_images = false;
};

std::string Fixed(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, v);
  return buffer;
}

void PrintHuman(const io::FlightReport& r) {
  std::cout << "flight       " << r.root << "\n";
  std::cout << "calibration  " << (r.calibration_file.empty() ? "(none)" : r.calibration_file)
            << "\n";
  std::cout << "poses        "
            << (r.poses_file.empty() ? "(none)"
                                     : r.poses_file + ": " + std::to_string(r.poses) + " poses, " +
                                           Fixed(r.pose_duration_s, 1) + " s, " +
                                           std::to_string(r.pose_gaps) + " gap(s)")
            << "\n";
  std::cout << "ground truth "
            << (r.ground_truth_file.empty()
                    ? "(none)"
                    : r.ground_truth_file + ": " + std::to_string(r.ground_truth_poses) +
                          " poses, " + Fixed(r.ground_truth_duration_s, 1) +
                          " s (evaluation only, not the prior)")
            << "\n";
  for (const io::CameraSummary& c : r.cameras) {
    std::cout << c.name << std::string(c.name.size() < 13 ? 13 - c.name.size() : 1, ' ') << c.frames
              << " frames, " << Fixed(c.duration_s, 1) << " s, " << Fixed(c.rate_hz, 2) << " Hz, "
              << c.dropped_frames << " dropped, " << c.image_width << "x" << c.image_height << ", "
              << c.bad_images << " bad image(s)\n";
  }
  std::cout << "stereo       " << r.stereo_pairs << " pairs, " << r.unpaired_frames
            << " unpaired, skew max " << Fixed(r.max_stereo_skew_ms, 3) << " ms, mean "
            << Fixed(r.mean_stereo_skew_ms, 3) << " ms, baseline " << Fixed(r.baseline_m, 3)
            << " m\n";
  if (!r.poses_file.empty()) {
    std::cout << "coverage     " << r.frames_without_pose << " frame(s) without a pose\n";
  }
  if (r.imu.present) {
    const io::ImuSummary& u = r.imu;
    std::cout << "imu          " << u.folder << ": " << u.samples << " samples, "
              << Fixed(u.duration_s, 1) << " s, " << Fixed(u.rate_hz, 2) << " Hz, " << u.gaps
              << " gap(s) (longest " << Fixed(u.max_gap_ms, 1) << " ms), " << u.saturated_samples
              << " saturated, " << u.rejected_rows << " bad row(s), " << u.frames_outside
              << " frame(s) outside its time; noise "
              << (u.noise_known ? "from sensor.yaml" : "unknown") << "\n";
  }
  for (const io::Problem& p : r.problems.items()) {
    std::cout << (p.severity == io::Severity::kError ? "error: " : "warning: ") << p.ToString()
              << "\n";
  }
  std::cout << "result       " << r.problems.CountErrors() << " error(s), "
            << r.problems.CountWarnings() << " warning(s), checked in " << Fixed(r.seconds, 2)
            << " s\n";
}

int RunCheck(CheckArgs& args, CommandContext& context) {
  args.options.check_images = !args.skip_images;
  args.options.progress = context.progress->Callback();
  const io::FlightReport report = io::CheckFlight(args.options);
  context.progress->Finish();
  if (args.json) {
    std::cout << io::ToJson(report).dump(2) << "\n";
  } else {
    PrintHuman(report);
  }
  if (report.problems.HasErrors()) return kExitBadInput;
  if (args.strict && report.problems.CountWarnings() > 0) return kExitFailure;
  return kExitOk;
}

}  // namespace

void AddCheckCommand(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Validate and summarise a recorded flight (EuRoC/ASL folders, Kalibr camchain, poses).\n"
      "Exit code: 0 clean, 1 warnings with --strict, 2 errors in the flight.\n"
      "Errors beyond what a flight can hold: distortion coefficients beyond +-" +
          io::FormatDouble(io::kMaxDistortionCoefficient) + ", focal lengths beyond " +
          io::FormatDouble(io::kMaxFocalLengthPx) +
          " px, positions beyond +-1e8 m, frame file "
          "names over " +
          std::to_string(io::kMaxFrameFileName) +
          " characters; --decode decodes only the images whose header passed.");
  auto& o = args->options.dataset;
  cmd->add_option("FLIGHT", o.root, "Flight folder (holds mav0/)")->required();
  cmd->add_option("--calib", o.calibration_path,
                  "Kalibr camchain.yaml (default: FLIGHT/camchain.yaml, *camchain*.yaml, "
                  "else mav0/camN/sensor.yaml)");
  cmd->add_option("--poses", o.poses_path,
                  "Pose file (the onboard estimate), EuRoC CSV or TUM (default: poses.csv, "
                  "poses.tum, poses.txt; never the ground truth unless named here; 'none' to "
                  "skip)");
  cmd->add_option("--ground-truth", o.ground_truth_path,
                  "True trajectory, EuRoC CSV or TUM (default: "
                  "mav0/state_groundtruth_estimate0/data.csv; 'none' to skip)");
  cmd->add_option("--max-pose-gap", o.max_pose_gap_s,
                  "Longest interval between poses that still interpolates a frame, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--stereo-tolerance", o.stereo_tolerance,
                  "Largest cam0/cam1 timestamp difference of a stereo pair, fraction of a frame "
                  "period")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 0.5));
  cmd->add_flag("--decode", args->options.decode_images,
                "Also decode every image (slow; finds corrupt image data)");
  cmd->add_flag("--no-images", args->skip_images, "Do not open the images at all");
  cmd->add_flag("--json", args->json, "Print the report as JSON");
  cmd->add_flag("--strict", args->strict, "Exit 1 when there are warnings");
  cmd->callback(
      [args, &context] { context.run = [args, &context] { return RunCheck(*args, context); }; });
}

}  // namespace flue::app
