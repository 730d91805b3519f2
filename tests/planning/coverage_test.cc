#include "planning/coverage.h"

#include <cmath>

#include <gtest/gtest.h>

#include "io/error.h"
#include "simulation/rig.h"

namespace flue::plan {
namespace {

// An ideal pinhole camera of the plan, placed at a waypoint: x down the axis
// (flue's rig is turned 90 degrees), z toward the wall.
struct View {
  Eigen::Vector3d origin;
  Eigen::Matrix3d world_from_cam;
  double tan_half_along, tan_half_across;

  bool Sees(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = world_from_cam.transpose() * (p - origin);
    return q.z() > 0 && std::abs(q.x() / q.z()) <= tan_half_along &&
           std::abs(q.y() / q.z()) <= tan_half_across;
  }
};

View ViewAt(const CoverageWaypoint& w, const CoverageOptions& o) {
  const Eigen::Vector3d z(std::cos(w.yaw_rad), std::sin(w.yaw_rad), 0), x(0, 0, -1);
  View v;
  v.origin = w.position_m;
  v.world_from_cam.col(0) = x;
  v.world_from_cam.col(1) = z.cross(x);
  v.world_from_cam.col(2) = z;
  v.tan_half_along = std::tan(o.fov_along_axis_rad / 2);
  v.tan_half_across = std::tan(o.fov_across_rad / 2);
  return v;
}

// Wall points seen by a view: rays over its image, intersected with the cone
// (radius r(z) = InRadius(z)) by bisection along each ray.
std::vector<Eigen::Vector3d> WallPoints(const View& v, const io::ChimneyGeometry& c) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 15; ++i) {
    for (int j = 0; j < 11; ++j) {
      const Eigen::Vector3d ray =
          v.world_from_cam * Eigen::Vector3d((i / 7.0 - 1) * v.tan_half_along * 0.999,
                                             (j / 5.0 - 1) * v.tan_half_across * 0.999, 1);
      double lo = 0, hi = 20;
      for (int k = 0; k < 60; ++k) {
        const double mid = (lo + hi) / 2;
        const Eigen::Vector3d p = v.origin + mid * ray;
        (std::hypot(p.x(), p.y()) < c.InRadius(p.z()) ? lo : hi) = mid;
      }
      const Eigen::Vector3d p = v.origin + lo * ray;
      if (p.z() > 0 && p.z() < c.height_m) points.push_back(p);
    }
  }
  return points;
}

// Zollverein: 98 m, inradius 2.75 m tapering to 2.2 m, 1.5 m standoff, the
// simulator's camera. Checked by projection, not by the planner's formulas:
// every image shares >= 50 % of its wall with the next image, and >= 50 % with
// the images one turn higher.
TEST(Coverage, ZollvereinPlanOverlapsByProjection) {
  CoverageOptions o;
  const auto rig = sim::SimulatedRig({1920, 1200, 0.2, 10});
  o.fov_along_axis_rad = sim::VerticalFovRad(rig[0].camera);
  o.fov_across_rad = 2 * std::atan(600.0 / rig[0].camera.intrinsics().fy);
  const CoveragePlan plan = PlanCoverage(o);
  const double frame_dt = 1 / o.frame_rate_hz;
  const double turn_s = 2 * M_PI / plan.angular_rate_rad_s;
  double worst_along = 1, worst_up = 1;
  // A sample of frames over the whole climb, away from the ends.
  for (double t = turn_s; t < plan.total_time_s - 2 * turn_s; t += plan.total_time_s / 53) {
    const View here = ViewAt(plan.At(t), o);
    const std::vector<Eigen::Vector3d> wall = WallPoints(here, o.chimney);
    ASSERT_GT(wall.size(), 100u);
    const View next = ViewAt(plan.At(t + frame_dt), o);
    std::vector<View> above;
    for (double u = t + turn_s - 3; u < t + turn_s + 3; u += frame_dt)
      above.push_back(ViewAt(plan.At(u), o));
    int along = 0, up = 0;
    for (const Eigen::Vector3d& p : wall) {
      along += next.Sees(p);
      bool seen_above = false;
      for (const View& a : above) seen_above = seen_above || a.Sees(p);
      up += seen_above;
    }
    worst_along = std::min(worst_along, static_cast<double>(along) / wall.size());
    worst_up = std::min(worst_up, static_cast<double>(up) / wall.size());
  }
  std::printf(
      "coverage: overlap along the path >= %.2f, between turns >= %.2f; %zu flights, %.0f m2 each, "
      "%.0f m2, %.0f s in all, pitch %.2f m, %.2f m/s\n",
      worst_along, worst_up, plan.flights.size(), plan.total_area_m2 / plan.flights.size(),
      plan.total_area_m2, plan.total_time_s, plan.pitch_m, plan.speed_mps);
  EXPECT_GE(worst_along, 0.5);
  EXPECT_GE(worst_up, 0.5);
  // The wall area is the cone's: 2 pi r_mean h.
  EXPECT_NEAR(plan.total_area_m2, 2 * M_PI * (2.75 + 2.2) / 2 * 98, 1.0);
  for (const CoverageFlight& f : plan.flights) EXPECT_LE(f.duration_s, o.flight_time_s + 1e-9);
}

TEST(Coverage, ConcaveFootprintIsSmallerThanFlat) {
  const double flat = 2 * 1.5 * std::tan(0.48);
  const double arc = ConcaveFootprintArc(2.75, 1.5, 0.48);
  EXPECT_LT(arc, flat);
  EXPECT_GT(arc, 0.85 * flat);
  // A huge radius is a flat wall.
  EXPECT_NEAR(ConcaveFootprintArc(1e6, 1.5, 0.48), flat, 1e-4);
}

TEST(Coverage, FrameRateLimitsTheSpeed) {
  CoverageOptions o;
  o.frame_rate_hz = 1;  // one image a second: the wall may move only half a footprint
  const CoveragePlan plan = PlanCoverage(o);
  EXPECT_LT(plan.speed_mps, 1.5);
  EXPECT_NEAR(plan.angular_rate_rad_s * o.chimney.inradius_bottom_m, 0.5 * plan.footprint_across_m,
              1e-9);
}

TEST(Coverage, BadOptionsAreRefused) {
  CoverageOptions o;
  o.standoff_m = 2.5;  // no room in a 2.2 m inradius
  EXPECT_THROW(PlanCoverage(o), InputError);
  o = CoverageOptions();
  o.overlap = 0.95;
  EXPECT_THROW(PlanCoverage(o), InputError);
}

}  // namespace
}  // namespace flue::plan
