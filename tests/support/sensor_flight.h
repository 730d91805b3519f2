#pragma once

// A simulated flight's sensors without images, for the fusion tests and bench: the
// helix of `flue simulate`, its true trajectory at 100 Hz, the 200 Hz IMU and the
// pose sources (simulation/pose_sources.h), in milliseconds instead of minutes.

#include <cstdint>
#include <string>

#include "io/trajectory.h"
#include "simulation/imu.h"
#include "simulation/pose_sources.h"

namespace flue::io::testing {

struct SensorFlightOptions {
  std::string preset = "mockup";
  double speed_mps = 0.5;
  double overlap = 0.5;
  double standoff_m = 1.5;
  double duration_s = 0;  // 0: the helix up the section
  std::uint64_t seed = 1;
  sim::PoseSourcesOptions sources;
};

struct SensorFlight {
  Trajectory truth;  // world_from_body, 100 Hz, half a second beyond the sources either side
  sim::SimulatedImu imu;
  sim::SimulatedPoseSources sources;
  double duration_s = 0;
};

SensorFlight SimulateSensorFlight(const SensorFlightOptions& options);

}  // namespace flue::io::testing
