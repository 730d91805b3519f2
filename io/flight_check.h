#pragma once

// Validation and summary of a recorded flight: what `flue check` prints. Every
// problem names its place (file and line, or image) and what is wrong. Reads the
// images' headers only, unless asked to decode them; never writes anything.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "io/imu_check.h"
#include "io/problem.h"
#include "io/progress.h"

namespace flue::io {

struct FlightCheckOptions {
  DatasetOptions dataset;
  bool check_images = true;    // read every image's header (size, truncation)
  bool decode_images = false;  // also decode every image (slow: finds corrupt data)
  ImuCheckOptions imu;         // thresholds of the IMU checks
  ProgressCallback progress;   // stages "image headers", "decoding images"
};

struct CameraSummary {
  std::string name;
  std::size_t frames = 0;
  double duration_s = 0;
  double rate_hz = 0;              // from the median frame interval
  std::size_t dropped_frames = 0;  // frames missing in gaps longer than 1.5 periods
  int image_width = 0;             // most common image size; 0 when unknown
  int image_height = 0;
  std::size_t bad_images = 0;       // missing, truncated, undecodable or of another size
  std::size_t unlisted_images = 0;  // files in data/ that data.csv does not name
};

struct FlightReport {
  std::string root;
  std::string calibration_file;
  std::string poses_file;         // the poses (the prior) came from here; empty: none
  std::string ground_truth_file;  // the flight's ground truth; empty: none
  std::size_t ground_truth_poses = 0;
  double ground_truth_duration_s = 0;
  std::vector<CameraSummary> cameras;
  std::size_t stereo_pairs = 0;
  std::size_t unpaired_frames = 0;  // of cam0 and cam1 together
  double max_stereo_skew_ms = 0;
  double mean_stereo_skew_ms = 0;
  double baseline_m = 0;  // 0 when unknown
  std::size_t poses = 0;
  double pose_duration_s = 0;
  std::size_t frames_without_pose = 0;  // before, after or in a gap of the trajectory
  std::size_t pose_gaps = 0;
  ImuSummary imu;  // imu.present false when the flight has no IMU
  double seconds = 0;  // time the check took
  Problems problems;

  bool Clean() const { return problems.items().empty(); }
};

// Throws flue::InputError only for invalid options and flue::Cancelled when the
// progress callback asks to stop; everything wrong with the flight is reported.
FlightReport CheckFlight(const FlightCheckOptions& options);

// `flue check --json`.
nlohmann::json ToJson(const FlightReport& report);

}  // namespace flue::io
