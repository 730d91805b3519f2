#pragma once

// Coverage flight: a helix inside the chimney at a fixed standoff from the wall,
// the camera facing the wall, climbing by the pitch that gives the requested
// overlap between turns, fast enough but no faster than the frame rate allows
// for the same overlap along the path; split into flights of one battery each.
//
// The footprint on a concave wall is smaller than on a flat one: across the
// axis it is the arc between the wall points hit by the image's side rays; along
// the axis the narrowest (image centre) extent 2 d tan(fov/2) is used.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/chimney_geometry.h"

namespace flue::plan {

struct CoverageOptions {
  io::ChimneyGeometry chimney;
  // Fields of view of the camera: along the chimney axis and across it. flue's
  // rig turns the cameras 90 degrees, so the image's long side runs along the axis.
  double fov_along_axis_rad = 1.3939;  // 2 atan(960 / 1150): the simulator's camera
  double fov_across_rad = 0.9608;      // 2 atan(600 / 1150)
  double standoff_m = 1.5;             // from the wall's inscribed circle
  double overlap = 0.5;                // between neighbouring images, both ways; [0, 0.9]
  double speed_mps = 1.5;              // the most the path may be flown at
  double frame_rate_hz = 10;
  double start_height_m = 1.0;    // camera height of the first turn above the floor
  double flight_time_s = 207;     // autonomous flight per battery (paper: 3:27 min)
  double waypoint_step_deg = 15;  // helix discretisation for the mission
  // The vehicle and the camera bound the helix's rate too (0 = no bound):
  double max_yaw_rate_deg_s = 0;  // the vehicle's yaw-rate limit (the helix yaws at its rate)
  // Motion blur: the wall crosses the image at omega R f / d px/s at the standoff d, for a
  // wall of radius R seen at focal length f (px, across the axis); over the exposure that
  // must stay within max_blur_px.
  double exposure_s = 0;
  double focal_px = 1150;  // the simulator's camera (fov_across's)
  double max_blur_px = 1.0;

  std::string Check() const;  // empty when usable
};

struct CoverageWaypoint {
  Eigen::Vector3d position_m{0, 0, 0};  // chimney frame
  double yaw_rad = 0;                   // heading of the camera axis, from +x counter-clockwise
  double t_s = 0;                       // time along its flight
};

struct CoverageFlight {
  std::vector<CoverageWaypoint> waypoints;
  double z_from_m = 0, z_to_m = 0;  // camera heights flown
  double area_m2 = 0;               // wall newly covered by this flight
  double duration_s = 0;
};

struct CoveragePlan {
  std::vector<CoverageFlight> flights;
  double pitch_m = 0;             // climb per turn
  double footprint_along_m = 0;   // on the wall, at the start height
  double footprint_across_m = 0;  // arc on the wall, at the start height
  double speed_mps = 0;           // as planned (may be below the option's)
  double angular_rate_rad_s = 0;  // of the helix, at the start height
  std::string speed_bound;        // what set it: "speed", "overlap", "yaw rate", "motion blur"
  double blur_px = 0;             // motion blur at the widest wall (0 without an exposure)
  double yaw_rate_deg_s = 0;      // the helix's yaw rate
  double total_area_m2 = 0;
  double total_time_s = 0;

  // Camera position and yaw at time t_s from the start of the first flight
  // (the flights joined end to end).
  CoverageWaypoint At(double t_s) const;

  // Kept to evaluate At().
  io::ChimneyGeometry chimney;
  double standoff_m = 0, start_z_m = 0, end_z_m = 0;
};

// Throws flue::InputError for invalid options (the standoff leaves no room, ...).
CoveragePlan PlanCoverage(const CoverageOptions& options);

// Arc length on a wall of radius r seen by a camera at standoff d under half-angle a.
double ConcaveFootprintArc(double r, double d, double half_angle_rad);

}  // namespace flue::plan
