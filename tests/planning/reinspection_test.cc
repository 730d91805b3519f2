#include "planning/reinspection.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "io/error.h"

namespace flue::plan {
namespace {

ReinspectionOptions Zollverein() {
  ReinspectionOptions o;  // round, 2.75 m to 2.2 m over 98 m
  o.start_m = {0, 0, 1};
  return o;
}

DefectTarget OnWall(int id, double theta_deg, double z, const io::ChimneyGeometry& c) {
  const double t = theta_deg * M_PI / 180, r = c.InRadius(z);
  return {id, {r * std::cos(t), r * std::sin(t), z}};
}

TEST(Reinspection, PoseIsAtTheStandoffAlongTheNormalFacingTheDefect) {
  const ReinspectionOptions o = Zollverein();
  const DefectTarget d = OnWall(7, 30, 20, o.chimney);
  const InspectionPose pose = PoseFor(d, o);
  EXPECT_NEAR((pose.position_m - d.position_m).norm(), 1.5, 1e-12);
  EXPECT_NEAR(pose.position_m.z(), 20, 1e-12);
  // The camera axis (yaw) points from the pose at the defect.
  const Eigen::Vector3d look = (d.position_m - pose.position_m).normalized();
  EXPECT_NEAR(std::atan2(look.y(), look.x()), pose.yaw_rad, 1e-12);
}

TEST(Reinspection, OctagonalPanelsUseThePanelNormal) {
  ReinspectionOptions o;
  o.chimney = {io::ChimneySection::kOctagonal, 1.8, 1.8, 4.4};
  o.standoff_m = 1.0;
  o.start_m = {0, 0, 1};
  // A point on the panel facing +x, off its centre: x = inradius.
  const DefectTarget d{1, {1.8, 0.5, 2.0}};
  const InspectionPose pose = PoseFor(d, o);
  EXPECT_NEAR(pose.position_m.x(), 0.8, 1e-12);
  EXPECT_NEAR(pose.position_m.y(), 0.5, 1e-12);
  EXPECT_NEAR(pose.yaw_rad, 0, 1e-12);
}

TEST(Reinspection, DefectsOffTheWallAndUnsafePosesAreNamed) {
  ReinspectionOptions o = Zollverein();
  try {
    PoseFor({4, {1.0, 0.0, 10.0}}, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("defect 4 at (1, 0, 10) m is not on the wall"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(PoseFor({5, {2.7, 0, 120}}, o), InputError);  // above the top
  o.standoff_m = 4.0;  // through the axis to within 0.4 m of the far wall
  try {
    PoseFor(OnWall(6, 0, 90, o.chimney), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("less than the 0.6 m safety margin"), std::string::npos)
        << e.what();
  }
}

// A view the operator chose (a source image's camera pose) is flown as given,
// and refused like any pose when it breaks the margin.
TEST(Reinspection, AChosenViewIsFlownAsGivenIfSafe) {
  const ReinspectionOptions o = Zollverein();
  DefectTarget d = OnWall(3, 90, 30, o.chimney);
  d.view_position_m = Eigen::Vector3d(0.3, 1.1, 29.6);
  d.view_yaw_rad = 1.4;
  const InspectionPose pose = PoseFor(d, o);
  EXPECT_EQ(pose.defect_id, 3);
  EXPECT_EQ(pose.position_m, *d.view_position_m);
  EXPECT_DOUBLE_EQ(pose.yaw_rad, 1.4);
  d.view_position_m = Eigen::Vector3d(0.0, 2.3, 30);  // 0.3 m from the wall
  try {
    PoseFor(d, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("choose another view"), std::string::npos) << e.what();
  }
}

TEST(Reinspection, OrderIsTheFastestTour) {
  const ReinspectionOptions o = Zollverein();
  std::vector<DefectTarget> defects;
  for (int i = 0; i < 7; ++i)
    defects.push_back(OnWall(i + 1, 47.0 * i * i, 3 + 5.5 * ((i * 3) % 7), o.chimney));
  const ReinspectionPlan plan = PlanReinspection(defects, o);
  ASSERT_EQ(plan.poses.size(), 7u);
  EXPECT_TRUE(plan.optimal);
  // Brute force over all visiting orders.
  std::vector<InspectionPose> poses;
  for (const DefectTarget& d : defects) poses.push_back(PoseFor(d, o));
  InspectionPose start;
  start.position_m = o.start_m;
  std::vector<int> order(7);
  std::iota(order.begin(), order.end(), 0);
  double best = 1e300;
  do {
    double t = LegTimeS(start, poses[order[0]], o) + LegTimeS(poses[order.back()], start, o);
    for (int k = 1; k < 7; ++k) t += LegTimeS(poses[order[k - 1]], poses[order[k]], o);
    best = std::min(best, t);
  } while (std::next_permutation(order.begin(), order.end()));
  EXPECT_NEAR(plan.flight_time_s, best + 7 * o.hover_s, 1e-9);
}

TEST(Reinspection, YawChangeCostsTimeEvenInPlace) {
  const ReinspectionOptions o = Zollverein();
  InspectionPose a, b;
  b.yaw_rad = M_PI / 2;
  EXPECT_NEAR(LegTimeS(a, b, o), 2.0, 1e-12);  // 90 deg at 45 deg/s
  b.position_m = {3, 0, 0};
  EXPECT_NEAR(LegTimeS(a, b, o), 3.0, 1e-12);  // the flight takes longer than the turn
}

TEST(Reinspection, LandingSpotEndsTheTour) {
  ReinspectionOptions o = Zollverein();
  o.landing_m = Eigen::Vector3d(0.5, 0.5, 0.7);
  const std::vector<DefectTarget> defects = {OnWall(1, 10, 30, o.chimney),
                                             OnWall(2, 200, 60, o.chimney)};
  const ReinspectionPlan plan = PlanReinspection(defects, o);
  InspectionPose start, land;
  start.position_m = o.start_m;
  land.position_m = *o.landing_m;
  const double expected = LegTimeS(start, plan.poses[0], o) +
                          LegTimeS(plan.poses[0], plan.poses[1], o) +
                          LegTimeS(plan.poses[1], land, o) + 2 * o.hover_s;
  EXPECT_NEAR(plan.flight_time_s, expected, 1e-9);
}

}  // namespace
}  // namespace flue::plan
