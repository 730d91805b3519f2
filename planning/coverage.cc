#include "planning/coverage.h"

#include <algorithm>
#include <cmath>

#include "io/error.h"

namespace flue::plan {

double ConcaveFootprintArc(double r, double d, double a) {
  // Camera at (r - d, 0) looking along +x; the ray at angle a meets the circle
  // |p| = r at s (the positive root); the footprint is the arc between +-a.
  const double c = r - d;
  const double s = -c * std::cos(a) + std::sqrt(r * r - c * c * std::sin(a) * std::sin(a));
  const double phi = std::atan2(s * std::sin(a), c + s * std::cos(a));
  return 2 * r * phi;
}

std::string CoverageOptions::Check() const {
  if (std::string e = chimney.Check(); !e.empty()) return e;
  if (!(fov_along_axis_rad > 0.05 && fov_along_axis_rad < 3 && fov_across_rad > 0.05 &&
        fov_across_rad < 3)) {
    return "fields of view must be in (0.05, 3) rad";
  }
  const double room = std::min(chimney.inradius_bottom_m, chimney.inradius_top_m);
  if (!(standoff_m > 0.2 && standoff_m < room - 0.2)) {
    return "standoff must leave 0.2 m to the axis (inradius " + std::to_string(room) + " m)";
  }
  if (!(overlap >= 0 && overlap <= 0.9)) return "overlap must be in [0, 0.9]";
  if (!(speed_mps > 0 && frame_rate_hz > 0 && flight_time_s > 10)) {
    return "speed, frame rate must be positive and flight time above 10 s";
  }
  if (!(start_height_m >= 0 && start_height_m < chimney.height_m))
    return "start height must lie inside the chimney";
  if (!(waypoint_step_deg >= 1 && waypoint_step_deg <= 90))
    return "waypoint step must be in [1, 90] deg";
  if (!(max_yaw_rate_deg_s >= 0 && exposure_s >= 0 && focal_px > 0 && max_blur_px > 0))
    return "yaw-rate limit and exposure must not be negative, focal length and blur positive";
  return {};
}

CoverageWaypoint CoveragePlan::At(double t_s) const {
  // The helix is flown at constant speed; its radius follows the taper.
  const double phi = angular_rate_rad_s * t_s;
  const double z = std::min(end_z_m, start_z_m + pitch_m * phi / (2 * M_PI));
  const double r = chimney.InRadius(z) - standoff_m;
  CoverageWaypoint w;
  w.position_m = {r * std::cos(phi), r * std::sin(phi), z};
  w.yaw_rad = std::remainder(phi, 2 * M_PI);
  w.t_s = t_s;
  return w;
}

CoveragePlan PlanCoverage(const CoverageOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  CoveragePlan plan;
  plan.chimney = o.chimney;
  plan.standoff_m = o.standoff_m;
  const double r0 = o.chimney.InRadius(o.start_height_m);
  plan.footprint_along_m = 2 * o.standoff_m * std::tan(o.fov_along_axis_rad / 2);
  // The narrowest arc across is at the top, where the chimney is narrowest.
  const double r_min = std::min(o.chimney.inradius_bottom_m, o.chimney.inradius_top_m);
  plan.footprint_across_m = ConcaveFootprintArc(r_min, o.standoff_m, o.fov_across_rad / 2);
  plan.pitch_m = (1 - o.overlap) * plan.footprint_along_m;
  // Along the path: the wall moves by at most (1 - overlap) of the arc between frames.
  const double path_radius = r0 - o.standoff_m;
  const double max_wall_speed = (1 - o.overlap) * plan.footprint_across_m * o.frame_rate_hz;
  const double helix_factor = std::hypot(path_radius, plan.pitch_m / (2 * M_PI));
  double rate = o.speed_mps / helix_factor;
  plan.speed_bound = "speed";
  const auto bound = [&](double limit, const char* why) {
    if (limit < rate) {
      rate = limit;
      plan.speed_bound = why;
    }
  };
  const double r_max = std::max(o.chimney.inradius_bottom_m, o.chimney.inradius_top_m);
  bound(max_wall_speed / o.chimney.inradius_bottom_m, "overlap");
  if (o.max_yaw_rate_deg_s > 0) bound(o.max_yaw_rate_deg_s * M_PI / 180, "yaw rate");
  // The wall at radius R moves across the image at omega R f / d px/s (the camera yaws with
  // the helix); the widest wall is the fastest.
  if (o.exposure_s > 0) {
    bound(o.max_blur_px * o.standoff_m / (r_max * o.focal_px * o.exposure_s), "motion blur");
  }
  plan.angular_rate_rad_s = rate;
  plan.speed_mps = rate * helix_factor;
  plan.yaw_rate_deg_s = rate * 180 / M_PI;
  plan.blur_px = rate * r_max * o.focal_px * o.exposure_s / o.standoff_m;
  // Climb until the footprint's top reaches the top of the chimney.
  plan.start_z_m = o.start_height_m;
  plan.end_z_m = std::max(plan.start_z_m, o.chimney.height_m - plan.footprint_along_m / 2);
  plan.total_time_s = (plan.end_z_m - plan.start_z_m) / plan.pitch_m * 2 * M_PI / rate;
  const int flights =
      std::max(1, static_cast<int>(std::ceil(plan.total_time_s / o.flight_time_s - 1e-9)));
  const double step_t = o.waypoint_step_deg * M_PI / 180 / rate;
  for (int f = 0; f < flights; ++f) {
    CoverageFlight flight;
    const double t0 = plan.total_time_s * f / flights, t1 = plan.total_time_s * (f + 1) / flights;
    for (double t = t0;; t += step_t) {
      CoverageWaypoint w = plan.At(std::min(t, t1));
      w.t_s -= t0;
      flight.waypoints.push_back(w);
      if (t >= t1) break;
    }
    flight.duration_s = t1 - t0;
    flight.z_from_m = flight.waypoints.front().position_m.z();
    flight.z_to_m = flight.waypoints.back().position_m.z();
    // The band of wall this flight adds: from its lowest footprint edge (the floor
    // for the first) to its highest (the top for the last).
    const double lo = f == 0 ? 0.0 : flight.z_from_m;
    const double hi = f + 1 == flights ? o.chimney.height_m : flight.z_to_m;
    const double r_mid = o.chimney.InRadius((lo + hi) / 2);
    flight.area_m2 = 2 * M_PI * r_mid * (hi - lo);
    plan.total_area_m2 += flight.area_m2;
    plan.flights.push_back(std::move(flight));
  }
  return plan;
}

}  // namespace flue::plan
