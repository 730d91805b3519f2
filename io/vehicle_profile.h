#pragma once

// A vehicle's limits for mission planning, from a YAML file (resources/vehicles/*.yaml is a
// sample): speed and yaw-rate limits, battery time, footprint radius, the cameras' exposure
// and the clearance to keep from the wall. Every key is required; a missing or non-positive
// one is an InputError naming the file, line and key.

#include <string>

namespace flue::io {

struct VehicleProfile {
  std::string name;
  double max_speed_mps = 1.5;
  double max_yaw_rate_deg_s = 45;
  double battery_time_s = 207;
  double footprint_radius_m = 0.25;
  double camera_exposure_s = 0.004;
  double wall_clearance_m = 0.5;
};

VehicleProfile ReadVehicleProfile(const std::string& path);

}  // namespace flue::io
