#include "planning/mission_builder.h"

#include <cmath>
#include <cstdio>

#include "io/error.h"

namespace flue::plan {

std::string MissionFrame::Check() const {
  if (!(std::abs(origin.latitude_deg) < 89.9 && std::abs(origin.longitude_deg) <= 180)) {
    return "origin latitude must be in (-89.9, 89.9) and longitude in [-180, 180]";
  }
  if (!(acceptance_radius_m > 0 && hold_s >= 0))
    return "acceptance radius must be positive, hold time not negative";
  if (landing_m && !landing_m->allFinite()) return "landing spot must be finite";
  if (!(descent_start_m > 0)) return "descent start height must be positive";
  return {};
}

void MissionFrameText::ApplyTo(MissionFrame& frame) const {
  double lat = 0, lon = 0, alt = 0;
  char extra = 0;
  if (std::sscanf(origin.c_str(), "%lf,%lf,%lf%c", &lat, &lon, &alt, &extra) != 3)
    throw InputError("origin '" + origin + "': expected LAT,LON,ALT in degrees and metres");
  if (autopilot != "px4" && autopilot != "ardupilot")
    throw InputError("autopilot '" + autopilot + "': expected px4 or ardupilot");
  frame.origin = {lat, lon, alt};
  frame.autopilot = autopilot == "px4" ? io::Autopilot::kPx4 : io::Autopilot::kArduPilot;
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

namespace {

// A mission of takeoff, one waypoint per pose and landing; shared by coverage
// and reinspection flights.
struct PoseStop {
  Eigen::Vector3d position_m;
  double yaw_rad;
  double hold_s;
};

// The waypoints between the last stop and a chosen landing spot: above it at the last
// altitude, then down to the descent's start (when that is lower).
std::vector<Eigen::Vector3d> Approach(const Eigen::Vector3d& last, const MissionFrame& frame) {
  if (!frame.landing_m) return {};
  const Eigen::Vector3d& spot = *frame.landing_m;
  std::vector<Eigen::Vector3d> points = {{spot.x(), spot.y(), last.z()}};
  const double start = spot.z() + frame.descent_start_m;
  if (start < last.z() - 1e-6) points.push_back({spot.x(), spot.y(), start});
  return points;
}

io::Mission MissionThrough(const std::vector<PoseStop>& stops, const Eigen::Vector3d& land_m,
                           double speed_mps, const MissionFrame& frame) {
  if (const std::string error = frame.Check(); !error.empty()) throw InputError(error);
  if (stops.empty()) throw InputError("a mission needs at least one waypoint");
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
  mission.items.push_back(global_item(io::kMavCmdNavTakeoff, stops.front().position_m));
  for (const PoseStop& stop : stops) {
    const double heading = CompassHeadingDeg(stop.yaw_rad, frame);
    if (frame.autopilot == io::Autopilot::kArduPilot) {
      io::MissionItem yaw;
      yaw.command = io::kMavCmdConditionYaw;
      yaw.frame = io::kMavFrameMission;
      yaw.params = {static_cast<float>(heading), 0, 0, 0};  // absolute, shortest way
      mission.items.push_back(yaw);
    }
    io::MissionItem item = global_item(io::kMavCmdNavWaypoint, stop.position_m);
    item.params = {static_cast<float>(stop.hold_s), static_cast<float>(frame.acceptance_radius_m),
                   0, static_cast<float>(heading)};
    mission.items.push_back(item);
  }
  if (frame.land_at_end) {
    const double heading = CompassHeadingDeg(stops.back().yaw_rad, frame);
    for (const Eigen::Vector3d& p : Approach(stops.back().position_m, frame)) {
      io::MissionItem item = global_item(io::kMavCmdNavWaypoint, p);
      item.params = {0, static_cast<float>(frame.acceptance_radius_m), 0,
                     static_cast<float>(heading)};
      mission.items.push_back(item);
    }
    io::MissionItem land = global_item(io::kMavCmdNavLand, frame.landing_m.value_or(land_m));
    // NAV_LAND: param1 abort altitude, param2 precision-land mode, param4 yaw (deg).
    land.params = {0, 0, 0, static_cast<float>(heading)};
    mission.items.push_back(land);
  }
  return mission;
}

std::vector<Eigen::Vector3d> PathThrough(const std::vector<PoseStop>& stops,
                                         const Eigen::Vector3d& land_m, const MissionFrame& frame) {
  std::vector<Eigen::Vector3d> path;
  if (stops.empty()) return path;
  const Eigen::Vector3d& first = stops.front().position_m;
  path.push_back({first.x(), first.y(), 0});
  for (const PoseStop& s : stops) path.push_back(s.position_m);
  if (frame.land_at_end) {
    for (const Eigen::Vector3d& p : Approach(stops.back().position_m, frame)) path.push_back(p);
    path.push_back(frame.landing_m.value_or(land_m));
  }
  return path;
}

std::vector<PoseStop> CoverageStops(const CoverageFlight& flight, const MissionFrame& frame) {
  std::vector<PoseStop> stops;
  for (const CoverageWaypoint& w : flight.waypoints)
    stops.push_back({w.position_m, w.yaw_rad, frame.hold_s});
  return stops;
}

std::vector<PoseStop> ReinspectionStops(const ReinspectionPlan& plan,
                                        const ReinspectionOptions& options) {
  std::vector<PoseStop> stops = {{options.start_m, options.start_yaw_rad, 0}};
  for (const InspectionPose& p : plan.poses)
    stops.push_back({p.position_m, p.yaw_rad, options.hover_s});
  return stops;
}

Eigen::Vector3d ReinspectionLanding(const ReinspectionOptions& options) {
  return options.landing_m.value_or(Eigen::Vector3d(options.start_m.x(), options.start_m.y(), 0));
}

}  // namespace

io::Mission CoverageMission(const CoverageFlight& flight, double speed_mps,
                            const MissionFrame& frame) {
  const std::vector<PoseStop> stops = CoverageStops(flight, frame);
  const Eigen::Vector3d first = stops.empty() ? Eigen::Vector3d::Zero() : stops.front().position_m;
  return MissionThrough(stops, {first.x(), first.y(), 0}, speed_mps, frame);
}

io::Mission ReinspectionMission(const ReinspectionPlan& plan, const ReinspectionOptions& options,
                                const MissionFrame& frame) {
  return MissionThrough(ReinspectionStops(plan, options), ReinspectionLanding(options),
                        options.speed_mps, frame);
}

std::vector<Eigen::Vector3d> CoveragePath(const CoverageFlight& flight, const MissionFrame& frame) {
  const std::vector<PoseStop> stops = CoverageStops(flight, frame);
  const Eigen::Vector3d first = stops.empty() ? Eigen::Vector3d::Zero() : stops.front().position_m;
  return PathThrough(stops, {first.x(), first.y(), 0}, frame);
}

std::vector<Eigen::Vector3d> ReinspectionPath(const ReinspectionPlan& plan,
                                              const ReinspectionOptions& options,
                                              const MissionFrame& frame) {
  return PathThrough(ReinspectionStops(plan, options), ReinspectionLanding(options), frame);
}

}  // namespace flue::plan
