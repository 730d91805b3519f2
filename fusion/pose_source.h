#pragma once

// A pose source for fusion: a named trajectory world_from_body in the IMU's clock,
// with its noise (given, or 0 to be estimated from the residuals), and the small
// pose and rotation helpers the fusion methods share.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/trajectory.h"

namespace flue::fusion {

struct PoseSource {
  std::string name;               // "laser"; names the source in reports and messages
  std::string file;               // where it came from, for messages
  io::Trajectory poses;           // world_from_body, stamps already in the IMU's clock
  double position_sigma_m = 0;    // per axis; 0: estimate from the residuals
  double rotation_sigma_deg = 0;  // per axis; 0: estimate
  double time_offset_s = 0;       // what was added to the file's stamps (for the report)
  // Odometry (visual odometry): only the motion between times is trusted, so the
  // smoother takes the source's relative motion over each state interval and the
  // sigmas above are random-walk densities, per sqrt(s). The baselines still take its
  // rows as absolute poses (as a vehicle filter fed the same rows would).
  bool relative = false;
  // Estimate a further clock offset (absolute sources, with an IMU): the smoother
  // carries each row's state on by the offset with the IMU's rates (first order, so
  // offsets of up to some 0.1 s; each pass starts from the last pass's estimate).
  bool estimate_time_offset = false;
};

// Standard deviations one fusion run used for a source.
struct SourceNoise {
  double position_m = 0.05;  // absolute rows, per axis
  double rotation_rad = 0.0175;
  double walk_position_m = 0.05;  // relative sources: per axis, per sqrt(s)
  double walk_rotation_rad = 0.01;
};

// Rows per second over the source's span (0 for fewer than two rows).
double RowRateHz(const io::Trajectory& poses);

// The source's pose at t_ns interpolated between rows no further apart than
// max_gap_ns; nullopt outside its span or in a gap.
std::optional<Eigen::Isometry3d> SourcePoseAt(const io::Trajectory& poses, std::int64_t t_ns,
                                              std::int64_t max_gap_ns);

// The gap beyond which a source is taken to have no pose: 3 median row periods, at
// least 50 ms.
std::int64_t MaxGapNs(const io::Trajectory& poses);

// Yaw (rotation about world z of the body's x axis), radians in (-pi, pi].
double YawRad(const Eigen::Matrix3d& world_from_body);
// a - b wrapped into (-pi, pi].
double WrapAngle(double a_minus_b);

// Throws flue::InputError naming the source and its file when a source has no rows,
// or when it never overlaps the others in time (with two or more sources) or the
// IMU's span [imu_start_ns, imu_end_ns] (when imu_end_ns > imu_start_ns).
void CheckOverlap(const std::vector<PoseSource>& sources, std::int64_t imu_start_ns,
                  std::int64_t imu_end_ns);

}  // namespace flue::fusion
