#pragma once

// flue fuse's core: any number of pose sources and the IMU into one trajectory.
//   1. initial estimate: the sources averaged at the state times (eq. (11),
//      rotations by Govindu's Lie-algebra averaging; fusion/pose_average.h);
//   2. the batch smoother (fusion/smoother.h), first with each source's given noise
//      (or FusionOptions::default_noise), then again with the noise of the sources
//      that gave none estimated robustly from the first pass's residuals;
//   3. per source: residuals against the fused trajectory, rows beyond
//      outlier_sigmas, and the runs of them as outlier episodes with their times;
//   4. baselines on the same inputs with the final noise: the error-state Kalman
//      filter (fusion/kalman_filter.h) and the variance-weighted average.

#include <cstdint>
#include <string>
#include <vector>

#include "fusion/kalman_filter.h"
#include "fusion/smoother.h"
#include "io/progress.h"

namespace flue::fusion {

struct FusionOptions {
  // Smoother states per second, [0.5, 200]; 0: 2 with an IMU (which carries each row
  // to its time, so states can be sparse: 10 minutes solve in about a second), 10
  // without (rows are interpolated between states).
  double state_rate_hz = 0;
  // The fused trajectory's rate (states carried by the IMU, fusion/imu_carry.h), and
  // the baselines' output times; 0: the state times. [0, 1000].
  double output_rate_hz = 50;
  int noise_passes = 2;          // 1: given/default noise only; 2: then estimated noise
  SourceNoise default_noise;     // first pass, for sources without given noise
  double robust_scale = 3;       // Cauchy scale, sigmas (SmootherOptions)
  double outlier_sigmas = 4;     // a row's position or rotation residual beyond this is an outlier
  double episode_merge_s = 0.5;  // outlier rows closer than this belong to one episode
  int episode_min_rows = 3;      // fewer outlier rows than this are not an episode
  int max_iterations = 30;       // per smoother pass
  int threads = 2;
  bool baselines = true;  // also run the Kalman filter and the average
  KalmanOptions kalman;
  ProgressCallback progress;  // stages "averaging", "smoothing (pass N)", "kalman filter"

  std::string Check() const;  // empty when usable
};

struct OutlierEpisode {
  std::int64_t start_ns = 0, end_ns = 0;  // first and last outlier row
  std::size_t rows = 0;
  double max_rotation_deg = 0, max_position_m = 0;  // largest residuals in it
  double mean_yaw_deg = 0;                          // mean yaw of the source minus the fused one
};

struct SourceReport {
  std::string name, file;
  std::size_t rows = 0, rows_used = 0;  // in the file; inside the fused span
  double rate_hz = 0;
  double time_offset_s = 0;  // given plus estimated: added to the file's stamps
  bool time_offset_estimated = false;
  SourceNoise noise;  // the final pass's
  bool noise_estimated = false;
  bool relative = false;
  double position_rms_m = 0, rotation_rms_deg = 0;  // absolute residuals, all rows used
  // Relative sources: residuals of the motions over the state intervals, per sqrt(s).
  double walk_position_rms = 0, walk_rotation_rms_deg = 0;
  // Of the rows (absolute) or intervals (relative) that are not outliers.
  double inlier_position_rms = 0, inlier_rotation_rms_deg = 0;
  std::size_t outlier_rows = 0;  // rows (absolute) or intervals (relative)
  std::vector<OutlierEpisode> episodes;
};

struct FusionResult {
  io::Trajectory fused;    // the smoother's, at output_rate_hz
  io::Trajectory kalman;   // empty without IMU or baselines
  io::Trajectory average;  // empty without baselines
  io::Trajectory initial;  // the smoother's initial estimate
  std::vector<SourceReport> sources;
  std::vector<SmootherState> states;  // with velocities and biases
  double state_rate_hz = 0;           // the one used
  int passes = 0, iterations = 0;
  double final_cost = 0;
  std::size_t pose_factors = 0, imu_factors = 0, kalman_rejected = 0;
  double seconds_smoother = 0, seconds_kalman = 0, seconds_average = 0;
};

// Times over the fused span (the sources' union cut to the IMU's span) at rate_hz
// (> 0). Throws flue::InputError naming source and file when sources do not
// overlap in time (CheckOverlap) or the span is shorter than two states.
std::vector<std::int64_t> SpanTimes(const FusionInput& input, double rate_hz);

// Throws flue::InputError for bad options or inputs, flue::Cancelled, flue::Error
// when the solver fails.
FusionResult Fuse(const FusionInput& input, const FusionOptions& options);

// Residual of a source row against a trajectory at its time: position (m) and
// rotation (rad) errors, yaw difference (rad). False where the trajectory has no pose.
struct RowResidual {
  std::int64_t t_ns = 0;
  double position_m = 0, rotation_rad = 0, yaw_rad = 0;
};
bool ResidualAt(const io::Trajectory& trajectory, const io::StampedPose& row, RowResidual* out);

}  // namespace flue::fusion
