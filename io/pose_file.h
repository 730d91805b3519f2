#pragma once

// Trajectory files:
//   EuRoC/ASL CSV  "#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m],
//                   q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], ..." (extra columns,
//                   e.g. velocities and biases of state_groundtruth_estimate0, ignored);
//   TUM            "timestamp tx ty tz qx qy qz qw", seconds, blank-separated, '#' comments.
// Both hold world_from_body (EuRoC: R = world, S = body).

#include <string>
#include <vector>

#include "io/problem.h"
#include "io/trajectory.h"

namespace flue::io {

enum class PoseFormat { kEurocCsv, kTum };

// EuRoC CSV for ".csv" or a first data row with commas (comments are not looked
// at unless there is no row), TUM otherwise.
PoseFormat GuessPoseFormat(const std::string& path, const std::string& content);

struct PoseFileContents {
  PoseFormat format = PoseFormat::kEurocCsv;
  Trajectory trajectory;  // the rows that parsed, in order
  Problems problems;      // one per rejected or suspicious row, "file:line: ..."
};

// Tolerant read for validation: a malformed row is reported and skipped.
// `place` names the file in problems (e.g. "mav0/state_groundtruth_estimate0/data.csv").
// Throws flue::IoError only when the file cannot be read at all.
PoseFileContents ReadPoseFileTolerant(const std::string& path, const std::string& place);

// Strict read: throws flue::InputError listing the problems of a bad file.
Trajectory ReadPoseFile(const std::string& path);

// Writers; throw flue::IoError on failure. Timestamps are written exactly
// (nanoseconds in CSV, seconds with 9 decimals in TUM).
void WriteEurocPoses(const std::string& path, const Trajectory& trajectory);
void WriteTumPoses(const std::string& path, const Trajectory& trajectory);

}  // namespace flue::io
