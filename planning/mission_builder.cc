#include "planning/mission_builder.h"

#include <cmath>

#include "io/error.h"

namespace flue::plan {

std::string MissionFrame::Check() const {
  if (!(std::abs(origin.latitude_deg) < 89.9 && std::abs(origin.longitude_deg) <= 180)) {
    return "origin latitude must be in (-89.9, 89.9) and longitude in [-180, 180]";
  }
  if (!(acceptance_radius_m > 0 && hold_s >= 0))
    return "acceptance radius must be positive, hold time not negative";
  return {};
}

double CompassHeadingDeg(double yaw_rad, const MissionFrame& frame) {
  // Chimney +x points at compass heading h; yaw turns counter-clockwise (toward
  // smaller headings) from there.
  const double heading = frame.x_axis_heading_deg - yaw_rad * 180 / M_PI;
  return heading - 360 * std::floor(heading / 360);
}

io::GeodeticPoint ToGeodetic(const Eigen::Vector3d& p, const MissionFrame& frame) {
  // Rotate the chimney frame into east-north-up: +x has compass heading h, i.e.
  // lies (90 - h) degrees counter-clockwise from east.
  const double a = (90 - frame.x_axis_heading_deg) * M_PI / 180;
  const Eigen::Vector3d enu(std::cos(a) * p.x() - std::sin(a) * p.y(),
                            std::sin(a) * p.x() + std::cos(a) * p.y(), p.z());
  return io::LocalFrame(frame.origin).ToGeodetic(enu);
}

io::Mission CoverageMission(const CoverageFlight& flight, double speed_mps,
                            const MissionFrame& frame) {
  if (const std::string error = frame.Check(); !error.empty()) throw InputError(error);
  if (flight.waypoints.empty()) throw InputError("coverage flight has no waypoints");
  io::Mission mission;
  mission.home = frame.origin;
  mission.autopilot = frame.autopilot;
  mission.cruise_speed_mps = mission.hover_speed_mps = speed_mps;
  auto global_item = [&](std::uint16_t command, const Eigen::Vector3d& p) {
    io::MissionItem item;
    item.command = command;
    item.frame = io::kMavFrameGlobalRelativeAlt;
    const io::GeodeticPoint g = ToGeodetic(p, frame);
    item.latitude_deg = g.latitude_deg;
    item.longitude_deg = g.longitude_deg;
    item.altitude_m = static_cast<float>(p.z());  // above home, the floor centre
    return item;
  };
  const Eigen::Vector3d first = flight.waypoints.front().position_m;
  io::MissionItem takeoff = global_item(io::kMavCmdNavTakeoff, first);
  mission.items.push_back(takeoff);
  for (const CoverageWaypoint& w : flight.waypoints) {
    const double heading = CompassHeadingDeg(w.yaw_rad, frame);
    if (frame.autopilot == io::Autopilot::kArduPilot) {
      io::MissionItem yaw;
      yaw.command = io::kMavCmdConditionYaw;
      yaw.frame = io::kMavFrameMission;
      yaw.params = {static_cast<float>(heading), 0, 0, 0};  // absolute, shortest way
      mission.items.push_back(yaw);
    }
    io::MissionItem item = global_item(io::kMavCmdNavWaypoint, w.position_m);
    item.params = {static_cast<float>(frame.hold_s), static_cast<float>(frame.acceptance_radius_m),
                   0, static_cast<float>(heading)};
    mission.items.push_back(item);
  }
  if (frame.land_at_end) {
    mission.items.push_back(
        global_item(io::kMavCmdNavLand, Eigen::Vector3d(first.x(), first.y(), 0)));
  }
  return mission;
}

}  // namespace flue::plan
