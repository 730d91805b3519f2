// flue import: a ROS 1 bag or ROS 2 bag (MCAP, .db3) to a flight folder, or --list what it holds.

#include <iomanip>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "io/error.h"
#include "pipeline/import_job.h"

namespace flue::app {

namespace {

void PrintProblems(const io::Problems& problems) {
  for (const io::Problem& p : problems.items())
    std::cout << (p.severity == io::Severity::kError ? "error: " : "warning: ") << p.ToString()
              << "\n";
}

void PrintListing(const pipeline::RecordingListing& l) {
  const bool ros1 = l.profile == "ros1";
  std::cout << "recording  " << l.path << " (" << l.format << ", " << l.bytes / 1e6 << " MB, "
            << (l.has_summary ? "with" : "without") << (ros1 ? " an index" : " a summary")
            << (l.library.empty() ? "" : "; " + l.library) << ")\n"
            << "span       " << (l.end_ns - l.start_ns) * 1e-9 << " s from " << l.start_ns
            << " ns\n";
  for (const pipeline::ImportTopic& t : l.topics)
    std::cout << std::left << std::setw(28) << t.topic << " " << std::setw(42) << t.type << " "
              << std::right << std::setw(7) << t.messages << " msgs " << std::fixed
              << std::setprecision(1) << std::setw(7) << t.rate_hz << " Hz  " << t.role << "\n"
              << std::defaultfloat << std::setprecision(6);
  PrintProblems(l.problems);
}

}  // namespace

void AddImportCommand(CLI::App& app, CommandContext& context) {
  auto recording = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  auto list = std::make_shared<bool>(false);
  auto json = std::make_shared<bool>(false);
  auto options = std::make_shared<pipeline::ImportJobOptions>();
  CLI::App* cmd = app.add_subcommand(
      "import",
      "Import a recording into a flight folder: a ROS 1 bag (format 2.0; uncompressed, bz2 or "
      "lz4 chunks; with or without its index) or a ROS 2 bag (MCAP: chunked or not, zstd, lz4; "
      "SQLite3 .db3; or the rosbag2 folder with metadata.yaml). Writes the stereo pair's images "
      "as PNG, the IMU, every pose topic as a trajectory (the chosen one as poses.csv) and, "
      "without --calib, a camchain.yaml from the cameras' CameraInfo and /tf_static. The kind "
      "is found by content. --list says what it holds and what flue would take for what.");
  cmd->add_option("RECORDING", *recording, "The .bag, .mcap or .db3 file, or a rosbag2 folder")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--out", *out_dir, "Flight folder to write (absent or empty)");
  cmd->add_flag("--list", *list, "List topics, types, counts, rates and roles; write nothing");
  cmd->add_flag("--json", *json, "Print the listing or the import summary as JSON");
  cmd->add_option("--cam0", options->cam0_topic, "Image topic of cam0 (upper camera)");
  cmd->add_option("--cam1", options->cam1_topic, "Image topic of cam1 (lower camera)");
  cmd->add_option("--imu", options->imu_topic, "sensor_msgs/Imu topic for mav0/imu0");
  cmd->add_option("--poses", options->poses_topic, "Pose topic for poses.csv");
  cmd->add_option("--calib", options->calibration_path,
                  "Kalibr camchain.yaml to copy in (default: made from CameraInfo and /tf_static)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--tf-world", options->tf_world,
                  "With --tf-body: poses.csv is the /tf chain world_from_body between the two "
                  "frames (e.g. --tf-world odom --tf-body base_link)");
  cmd->add_option("--tf-body", options->tf_body, "The body frame of --tf-world");
  cmd->add_option("--stereo-tolerance", options->stereo_tolerance,
                  "Stereo pairs: stamps within this fraction of the frame period")
      ->capture_default_str();
  cmd->add_option("--threads", options->encoder_threads, "PNG encoding threads (0: one per core)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  cmd->add_option("--png-level", options->png_compression,
                  "PNG compression 0..9, lossless at every level: 0 stores the rows (fastest: "
                  "a 2 GB bag in about cp's time), 1 about halves the folder at 4x the time")
      ->capture_default_str()
      ->check(CLI::Range(0, 9));
  cmd->add_flag("!--no-crc", options->check_crc, "Do not check the recording's CRC32s");
  cmd->callback([=, &context] {
    context.run = [=, &context] {
      options->progress = context.progress->Callback();
      if (*list) {
        const pipeline::RecordingListing l = pipeline::ListRecording(*recording, *options);
        context.progress->Finish();
        if (*json)
          std::cout << pipeline::ToJson(l).dump(2) << "\n";
        else
          PrintListing(l);
        return kExitOk;
      }
      if (out_dir->empty()) throw InputError("flue import: give --out FLIGHT (or --list)");
      const pipeline::ImportJobSummary s = pipeline::RunImportJob(*recording, *out_dir, *options);
      context.progress->Finish();
      if (*json) {
        std::cout << pipeline::ToJson(s).dump(2) << "\n";
        return kExitOk;
      }
      PrintListing(s.recording);
      std::cout << "imported   " << s.frames0 << " + " << s.frames1 << " frames (" << s.stereo_pairs
                << " stereo pairs), " << s.imu_rows << " IMU rows, " << s.trajectory_files.size()
                << " trajectories (" << s.poses << " poses in poses.csv) into " << s.out_dir
                << " in " << s.seconds << " s (" << s.mb_per_s << " MB/s)\n";
      std::cout << "calibration "
                << (s.calibration.empty() ? std::string("none written") : s.calibration) << "\n";
      if (s.recording.cut_at)
        std::cout << "cut        the recording ends mid-record at byte " << *s.recording.cut_at
                  << "; everything complete before it was imported\n";
      return kExitOk;
    };
  });
}

}  // namespace flue::app
