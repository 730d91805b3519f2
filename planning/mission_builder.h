#pragma once

// Turns planned paths (chimney frame) into missions the vehicle accepts: PX4 and
// ArduPilot take only global frames, so positions go to latitude / longitude /
// altitude above home around the chimney's geodetic origin. Yaw is a compass
// heading (degrees from north, clockwise): param4 of NAV_WAYPOINT for PX4, and a
// CONDITION_YAW item before each waypoint for ArduPilot, which ignores param4.

#include <optional>
#include <vector>

#include "io/mission.h"
#include "planning/coverage.h"
#include "planning/reinspection.h"

namespace flue::plan {

struct MissionFrame {
  io::GeodeticPoint origin;        // the floor centre on the chimney axis
  double x_axis_heading_deg = 90;  // compass heading of the chimney frame's +x (90: east)
  io::Autopilot autopilot = io::Autopilot::kPx4;
  double acceptance_radius_m = 0.2;
  double hold_s = 0;        // at each waypoint
  bool land_at_end = true;  // NAV_LAND back at the first waypoint's foot
  // A chosen landing spot (chimney frame; `flue landing`, --land): the mission then flies
  // above it at its last waypoint's altitude, descends straight down to descent_start_m
  // above it, and lands there with NAV_LAND. Unset: NAV_LAND below the first waypoint
  // (coverage) or at the reinspection's own landing.
  std::optional<Eigen::Vector3d> landing_m;
  double descent_start_m = 1.0;  // height above the spot where the final descent begins

  std::string Check() const;
};

// Where the chimney stands and who flies, as a user types it: the command
// line's --origin and --autopilot, the GUI's missions panel. One default place
// and one parser for both.
struct MissionFrameText {
  std::string origin = "51.4865,7.0434,0";  // LAT,LON,ALT of the floor centre (deg, deg, m)
  std::string autopilot = "px4";            // px4 or ardupilot
  // Sets `frame`'s origin and autopilot; flue::InputError naming the text at fault.
  void ApplyTo(MissionFrame& frame) const;
};

// Compass heading (deg, [0, 360)) of a direction given as yaw in the chimney
// frame (rad, counter-clockwise from +x).
double CompassHeadingDeg(double yaw_rad, const MissionFrame& frame);
// Geodetic position of a point of the chimney frame.
io::GeodeticPoint ToGeodetic(const Eigen::Vector3d& p_in_chimney, const MissionFrame& frame);

// One coverage flight as a mission: takeoff, the helix waypoints, landing.
io::Mission CoverageMission(const CoverageFlight& flight, double speed_mps,
                            const MissionFrame& frame);

// A reinspection flight: takeoff at the start, each pose with its hover time and
// heading, landing at the landing spot (or back below the start).
io::Mission ReinspectionMission(const ReinspectionPlan& plan, const ReinspectionOptions& options,
                                const MissionFrame& frame);

// The positions (chimney frame) a mission's vehicle passes in order: the ground below the
// first waypoint (takeoff), each waypoint, the landing approach, the landing spot. What the
// clearance of planning/clearance.h is measured along.
std::vector<Eigen::Vector3d> CoveragePath(const CoverageFlight& flight, const MissionFrame& frame);
std::vector<Eigen::Vector3d> ReinspectionPath(const ReinspectionPlan& plan,
                                              const ReinspectionOptions& options,
                                              const MissionFrame& frame);

}  // namespace flue::plan
