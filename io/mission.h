#pragma once

// A mission as the vehicle stores it: MAVLink mission items (MAV_CMD, frame,
// params 1-4, x = latitude, y = longitude, z = altitude), with the planned home.
// Written as a QGroundControl .plan (JSON, fileType "Plan", items as SimpleItem
// with seven params), which QGroundControl opens and uploads to PX4 and ArduPilot.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/geodesy.h"

namespace flue::io {

// The MAVLink values used here (common.xml).
enum MavCmd : std::uint16_t {
  kMavCmdNavWaypoint = 16,
  kMavCmdNavLand = 21,
  kMavCmdNavTakeoff = 22,
  kMavCmdConditionYaw = 115,
};
enum MavFrame : std::uint8_t {
  kMavFrameMission = 2,
  kMavFrameGlobalRelativeAlt = 3,  // altitude above home
};
enum class Autopilot { kPx4, kArduPilot };

struct MissionItem {
  std::uint16_t command = kMavCmdNavWaypoint;
  std::uint8_t frame = kMavFrameGlobalRelativeAlt;
  std::array<float, 4> params{0, 0, 0, 0};  // NAV_WAYPOINT: hold s, accept m, pass m, yaw deg
  double latitude_deg = 0;
  double longitude_deg = 0;
  float altitude_m = 0;
  bool autocontinue = true;
};

struct Mission {
  std::vector<MissionItem> items;
  GeodeticPoint home;
  double cruise_speed_mps = 1.5;
  double hover_speed_mps = 1.5;
  Autopilot autopilot = Autopilot::kPx4;
};

// flue::IoError when writing fails.
void WriteQgcPlan(const std::string& path, const Mission& mission);
// flue::InputError naming what is wrong in a .plan that is not a mission of SimpleItems.
Mission ReadQgcPlan(const std::string& path);

}  // namespace flue::io
