#pragma once

// `flue import`: a recording (ROS 2 MCAP or .db3, CDR-encoded; ROS 1 bag;
// import/recording.h) to the flight folder every other command reads
// (io/dataset.h), read once, front to back:
//   FLIGHT/mav0/cam0/data.csv + data/<t_ns>.png     the stereo pair's upper camera
//   FLIGHT/mav0/cam1/data.csv + data/<t_ns>.png     ... and lower one
//   FLIGHT/mav0/imu0/data.csv                       EuRoC IMU rows, when an IMU topic exists
//   FLIGHT/trajectories/<topic>.csv                 every pose topic, EuRoC CSV, world_from_body
//   FLIGHT/poses.csv                                the chosen pose topic
//   FLIGHT/trajectories/tf_<world>_<body>.csv       --tf-world/--tf-body: the /tf chain
//   FLIGHT/camchain.yaml                            the user's Kalibr calibration, copied;
//                                                   else made from the cameras' CameraInfo
//                                                   with extrinsics from /tf_static (or the
//                                                   CameraInfos' R and P for cam1)
// Times are the messages' header stamps (ns). Lossless image encodings give
// PNGs with the recording's exact pixels (Bayer mosaics are debayered).
//
// Topic choice, each overridable: cam0/cam1 are the lexically first two image
// topics of one message type whose rates agree within 5 %, the upper one (by
// /tf_static, in the IMU frame, z up) cam0; imu0 the lexically
// first sensor_msgs/Imu topic; poses.csv the lexically first pose topic (or the
// /tf chain when --tf-world and --tf-body are given); a camera's CameraInfo is
// the sensor_msgs/CameraInfo topic beside its image topic (/cam0/camera_info
// for /cam0/image_raw or /cam0/image_raw/compressed). Until
// the pass has seen every topic, every image topic is written to a staging
// folder, FLIGHT/.import (removed at the end), so a recording without a summary
// is still read once.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "import/recording.h"
#include "io/problem.h"
#include "io/progress.h"

namespace flue::pipeline {

struct ImportJobOptions {
  std::string cam0_topic;        // empty: chosen as above
  std::string cam1_topic;        // empty: chosen as above
  std::string imu_topic;         // empty: chosen as above
  std::string poses_topic;       // empty: chosen as above
  std::string calibration_path;  // Kalibr camchain.yaml to copy in; empty: from CameraInfo
  std::string tf_world, tf_body;  // both or neither: poses.csv from the /tf chain between them
  // cam0 and cam1 frames further apart than this fraction of cam0's frame
  // period are not a stereo pair (reported). Range (0, 0.5].
  double stereo_tolerance = 0.25;
  int png_compression = 0;    // 0..9, lossless at every level; 0 stores (fastest), 1 halves
  int encoder_threads = 0;    // PNG encoding threads; 0: one per core
  bool check_crc = true;      // MCAP chunk and data-section CRC32s
  ProgressCallback progress;  // stage "reading" (KiB of the recording)

  // Empty when usable, else what is wrong.
  std::string Check() const;
};

struct ImportTopic {
  std::string topic;
  std::string type;      // schema name, "sensor_msgs/msg/Image"
  std::string encoding;  // message encoding, "cdr"
  std::size_t messages = 0;
  std::size_t imported = 0;                 // written to the flight
  std::size_t skipped = 0;                  // undecodable, bad, or timestamps going backwards
  std::uint64_t first_ns = 0, last_ns = 0;  // log times
  double rate_hz = 0;                       // from the log times; 0 below 2 messages
  // "cam0", "cam1", "imu0", "poses", "trajectory", "camera_info cam0", "tf_static",
  // "tf", or why not imported
  std::string role;
};

struct RecordingListing {
  std::string path;
  std::uint64_t bytes = 0;
  std::string format;            // "MCAP", "ROS 1 bag 2.0", "rosbag2 SQLite3", ...
  std::string profile, library;  // from the MCAP Header; "ros1" for a ROS 1 bag
  bool has_summary = false;      // an MCAP summary, a bag's index
  std::vector<ImportTopic> topics;  // sorted by name
  std::uint64_t start_ns = 0, end_ns = 0;
  std::string cam0, cam1, imu, poses;   // the chosen topics; empty when none
  std::string camera_info0, camera_info1;
  // Image topic -> its camera's height (m) in the IMU frame, from /tf_static;
  // orders an unnamed stereo pair (the upper camera is cam0).
  std::map<std::string, double> camera_height;
  std::optional<std::uint64_t> cut_at;  // where the file is cut off
  io::Problems problems;
};

struct ImportJobSummary {
  RecordingListing recording;
  std::string out_dir;
  std::size_t frames0 = 0, frames1 = 0;
  std::size_t stereo_pairs = 0;
  std::size_t unpaired0 = 0, unpaired1 = 0;  // frames without a partner within tolerance
  std::size_t imu_rows = 0;
  std::vector<std::string> trajectory_files;  // relative to out_dir
  std::size_t poses = 0;                      // in poses.csv
  bool calibration_copied = false;
  // How camchain.yaml came about: "copied from PATH", "from CameraInfo ...", or
  // empty when none was written (the problems say why).
  std::string calibration;
  std::string tf_trajectory;  // relative to out_dir; empty without --tf-world
  double seconds = 0;
  double mb_per_s = 0;  // recording bytes / seconds
};

nlohmann::json ToJson(const RecordingListing& listing);
nlohmann::json ToJson(const ImportJobSummary& summary);

// Reads the recording once (payloads not decoded) and says what an import
// would take for what. flue::InputError for a file that is not MCAP or topics
// named in `options` that it lacks.
RecordingListing ListRecording(const std::string& path, const ImportJobOptions& options);

// Imports `recording` into `out_dir` (absent or empty). Problems of the
// recording (a cut, bad CRCs, bad messages, each naming file, byte offset, topic
// and message index) are in the summary; flue::InputError when nothing usable
// remains or the options are bad, flue::IoError when writing fails,
// flue::Cancelled from progress. The staging folder is removed in every case.
ImportJobSummary RunImportJob(const std::string& recording, const std::string& out_dir,
                              const ImportJobOptions& options);

// Picks the roles of `listing.topics` (as above); throws flue::InputError for a
// named topic that is missing or of the wrong type. Shared by both functions.
void ChooseTopics(const ImportJobOptions& options, RecordingListing& listing);

// The listing's fields that come from the reader's report (format, size, cut, problems).
void DescribeRecording(const import::RecordingReport& report, RecordingListing& listing);

// "/vehicle/pose" -> "vehicle_pose".
std::string TopicFileName(const std::string& topic);

// A TFMessage topic of static transforms: its name ends in "tf_static".
bool IsStaticTf(const std::string& topic);

}  // namespace flue::pipeline
