#pragma once

// `flue fuse`: pose sources (EuRoC CSV or TUM files) and optionally the flight's IMU
// into one trajectory (fusion/fusion.h). Writes into the output folder
//   fused.csv, fused.tum         the smoother's trajectory (world_from_body)
//   baselines/kalman.tum         the error-state Kalman filter (with an IMU)
//   baselines/average.tum        the variance-weighted average, eq. (11)
//   report.json                  per source: rows, rate, noise, residuals, outlier
//                                episodes with times; per method: ATE and the largest
//                                yaw error with a truth; solver numbers and times
//   plot.png                     x, y, z and yaw per source and fused over time (with a
//                                truth also the yaw and position errors)

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "fusion/accuracy.h"
#include "fusion/fusion.h"
#include "io/progress.h"

namespace flue::pipeline {

struct FuseSourceSpec {
  std::string name;                   // unique; reports and flags use it
  std::string path;                   // EuRoC pose CSV or TUM
  double position_sigma_m = 0;        // 0: estimated (relative: m per sqrt(s))
  double rotation_sigma_deg = 0;      // 0: estimated (relative: deg per sqrt(s))
  double time_offset_s = 0;           // added to the file's stamps to give IMU time
  bool relative = false;              // odometry: only its motion is trusted (fusion/pose_source.h)
  bool estimate_time_offset = false;  // refine time_offset_s in the smoother (with an IMU)
  // Where the source's frame sits on the body (IMU): its rows are world_from_sensor
  // and become world_from_body = world_from_sensor * body_from_sensor^-1.
  Eigen::Isometry3d body_from_sensor = Eigen::Isometry3d::Identity();
};

struct FuseJobOptions {
  std::vector<FuseSourceSpec> sources;  // one or more
  std::string imu_dir;                  // EuRoC imu0 folder (data.csv, sensor.yaml); empty: no IMU
  std::string out_dir;                  // created if missing
  std::string truth_path;               // optional true trajectory (EuRoC CSV or TUM), for ATE
  fusion::FusionOptions fusion;
  ProgressCallback progress;  // "reading", the fusion's stages, "writing"

  std::string Check() const;  // empty when usable
};

struct MethodAccuracy {
  std::string method;  // "fused", "kalman", "average", or a source's name
  fusion::Accuracy accuracy;
};

struct FuseJobSummary {
  fusion::FusionResult result;
  std::size_t imu_samples = 0;
  double imu_rate_hz = 0;
  std::vector<MethodAccuracy> accuracy;  // with a truth: methods, then sources
  double seconds_total = 0;
};

// report.json's content.
nlohmann::json ToJson(const FuseJobOptions& options, const FuseJobSummary& summary);

// Throws flue::InputError naming file and row for a bad source, IMU or truth file
// (NaNs, unsorted rows, malformed rows, an IMU with gaps or without sensor.yaml) and
// for sources that never overlap in time; flue::IoError when writing fails;
// flue::Cancelled; flue::Error when the solver fails.
FuseJobSummary RunFuse(const FuseJobOptions& options);

}  // namespace flue::pipeline
