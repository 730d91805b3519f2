#pragma once

// Simulated pose sources of a flight (issue 23): what the estimators on board a
// chimney drone report besides the IMU, each as world_from_body at its own rate and
// phase, seeded and deterministic. Chimney frame = world: the axis is world z.
//   laser  3D-laser tracking against the wall: low rate, good radial position, but
//          yaw misregistration EPISODES of up to 10 deg lasting seconds (the chimney
//          is rotationally symmetric, so the scan matcher slips about the axis: yaw and
//          the position turn about the axis together);
//   vo     visual odometry: noisy relative motions chained from the true start pose,
//          so position and yaw random-walk away from the truth;
//   tags   the absolute pose of a down-looking AprilTag floor camera: small noise,
//          absolute yaw, no rows above a height (the tags are lost up there).
// Written by `flue simulate` into OUT/sources/{laser,vo,tags}.csv (EuRoC pose CSV)
// with OUT/sources/sources.json saying what each is, its noise and, for the laser,
// the true episodes.

#include <cstdint>
#include <string>
#include <vector>

#include "io/trajectory.h"
#include "simulation/flight_path.h"

namespace flue::sim {

struct LaserSourceOptions {
  double rate_hz = 10;
  double radial_noise_m = 0.01;  // white, per row, from the axis
  double tangential_noise_m = 0.02;
  double vertical_noise_m = 0.02;
  double yaw_noise_deg = 0.5;
  double tilt_noise_deg = 0.2;  // roll and pitch, each
  double episode_max_deg = 10;  // |misregistration| in [max / 2, max]
  double episode_min_s = 2;     // length, uniform in [min, max]
  double episode_max_s = 6;
  double episode_gap_min_s = 8;  // between episodes (and before the first)
  double episode_gap_max_s = 20;
  double episode_ramp_s = 0.2;  // the slip and the recovery take this long
};

struct VoSourceOptions {
  double rate_hz = 20;
  double position_walk_m_per_sqrt_s = 0.02;  // per axis, in the body frame
  double yaw_walk_deg_per_sqrt_s = 0.3;
  double tilt_walk_deg_per_sqrt_s = 0.03;  // roll and pitch, each
};

struct TagSourceOptions {
  double rate_hz = 10;
  double position_noise_m = 0.01;   // per axis
  double rotation_noise_deg = 0.3;  // per axis
  double max_height_m = 2.2;        // above the section's floor; no rows higher up
};

struct PoseSourcesOptions {
  LaserSourceOptions laser;
  VoSourceOptions vo;
  TagSourceOptions tags;

  std::string Check() const;  // empty when usable
};

struct YawEpisode {
  double start_s = 0, end_s = 0;  // path time, ramps included
  double yaw_deg = 0;             // the plateau's misregistration
};

struct SimulatedPoseSources {
  io::Trajectory laser, vo, tags;
  std::vector<YawEpisode> laser_episodes;
};

// The sources along `path` for path times [0, duration_s], stamped start_ns + t;
// `floor_z_m` is the section's floor for the tags' height limit. The same seed
// gives the same numbers. flue::InputError for bad options.
SimulatedPoseSources SimulatePoseSources(const HelixPath& path, std::int64_t start_ns,
                                         double duration_s, double floor_z_m,
                                         const PoseSourcesOptions& options, std::uint64_t seed);

// DIR/{laser,vo,tags}.csv and DIR/sources.json (the folder must exist); flue::IoError
// when writing fails.
void WritePoseSources(const std::string& dir, const SimulatedPoseSources& sources,
                      const PoseSourcesOptions& options);

}  // namespace flue::sim
