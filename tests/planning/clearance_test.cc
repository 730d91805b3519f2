// Clearance of a planned path from the chimney's wall and what stands off it.

#include "planning/clearance.h"

#include <cmath>

#include <gtest/gtest.h>

#include "io/error.h"
#include "planning/coverage.h"
#include "planning/mission_builder.h"

namespace flue::plan {
namespace {

io::ChimneyGeometry Straight(double r) {
  io::ChimneyGeometry c;
  c.inradius_bottom_m = c.inradius_top_m = r;
  c.height_m = 20;
  return c;
}

TEST(Clearance, HelixKeepsTheStandoffLessTheBody) {
  CoverageOptions o;
  o.chimney = Straight(2.5);
  o.standoff_m = 1.2;
  const CoveragePlan plan = PlanCoverage(o);
  MissionFrame frame;
  frame.landing_m = Eigen::Vector3d(0.3, 0.2, 0.0);
  const std::vector<Eigen::Vector3d> path = CoveragePath(plan.flights.front(), frame);
  const ClearanceReport r = WallClearance(o.chimney, path, 0.25, 0.5);
  EXPECT_NEAR(r.min_clearance_m, 1.2 - 0.25, 1e-6);
  EXPECT_TRUE(r.kept);
  EXPECT_FALSE(r.obstacle_nearest);
  EXPECT_EQ(r.segments_m.size(), path.size() - 1);
  // The approach ends at the spot, after a descent straight down over it.
  EXPECT_TRUE(path.back().isApprox(*frame.landing_m));
  EXPECT_NEAR(path[path.size() - 2].z(), 1.0, 1e-9);
  EXPECT_FALSE(WallClearance(o.chimney, path, 0.25, 1.0).kept);
}

TEST(Clearance, ALadderOffTheWallIsKeptClearOf) {
  const io::ChimneyGeometry c = Straight(2.0);
  // A straight climb 1 m from the axis, and a ladder's rail 0.4 m off the wall beside it.
  const std::vector<Eigen::Vector3d> path = {{1.0, 0, 0}, {1.0, 0, 5}};
  std::vector<Eigen::Vector3f> ladder;
  for (int k = 0; k <= 50; ++k) ladder.emplace_back(1.6f, 0.0f, 0.1f * static_cast<float>(k));
  const ClearanceReport wall = WallClearance(c, path, 0.2, 0.5);
  EXPECT_NEAR(wall.min_clearance_m, 0.8, 1e-9);
  const ClearanceReport with = WallClearance(c, path, 0.2, 0.5, ladder);
  EXPECT_NEAR(with.min_clearance_m, 0.6 - 0.2, 1e-6);
  EXPECT_TRUE(with.obstacle_nearest);
  EXPECT_FALSE(with.kept);
  EXPECT_THROW(WallClearance(c, path, -1, 0), InputError);
}

}  // namespace
}  // namespace flue::plan
