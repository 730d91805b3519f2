#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/geodesy.h"
#include "planning/mission_builder.h"
#include "tests/support/flight_fixture.h"

namespace flue::plan {
namespace {

// Zollverein, Essen.
const io::GeodeticPoint kOrigin{51.4865, 7.0434, 80.0};

TEST(Geodesy, LocalFrameRoundTripAndMeridianArc) {
  const io::LocalFrame frame(kOrigin);
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3.2, -1.5, 98), Eigen::Vector3d(-250, 400, 12)}) {
    EXPECT_LT((frame.ToEnu(frame.ToGeodetic(p)) - p).norm(), 1e-6) << p.transpose();
  }
  // 100 m north: dlat = 100 / (M + h), M the meridian radius of curvature (WGS84).
  const double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const double s = std::sin(kOrigin.latitude_deg * M_PI / 180);
  const double m = a * (1 - e2) / std::pow(1 - e2 * s * s, 1.5) + kOrigin.altitude_m;
  const io::GeodeticPoint north = frame.ToGeodetic({0, 100, 0});
  EXPECT_NEAR(north.latitude_deg - kOrigin.latitude_deg, 100 / m * 180 / M_PI, 1e-8);
  EXPECT_NEAR(north.longitude_deg, kOrigin.longitude_deg, 1e-12);
}

TEST(Mission, HeadingsAreCompassDegrees) {
  MissionFrame frame;  // chimney +x points east
  EXPECT_NEAR(CompassHeadingDeg(0, frame), 90, 1e-12);
  EXPECT_NEAR(CompassHeadingDeg(M_PI / 2, frame), 0, 1e-12);    // +y: north
  EXPECT_NEAR(CompassHeadingDeg(M_PI, frame), 270, 1e-12);      // -x: west
  frame.x_axis_heading_deg = 0;                                 // +x north
  EXPECT_NEAR(CompassHeadingDeg(-M_PI / 2, frame), 90, 1e-12);  // -y: east
  const io::GeodeticPoint p = ToGeodetic({10, 0, 0}, frame);
  EXPECT_GT(p.latitude_deg, frame.origin.latitude_deg);
}

CoverageFlight SmallFlight() {
  CoverageOptions o;
  o.chimney.height_m = 12;
  return PlanCoverage(o).flights.front();
}

TEST(Mission, CoverageMissionForPx4RoundTripsThroughQgcPlan) {
  io::testing::TempDir dir;
  MissionFrame frame;
  frame.origin = kOrigin;
  const CoverageFlight flight = SmallFlight();
  const io::Mission mission = CoverageMission(flight, 1.5, frame);
  ASSERT_EQ(mission.items.size(), flight.waypoints.size() + 2);
  EXPECT_EQ(mission.items.front().command, io::kMavCmdNavTakeoff);
  EXPECT_EQ(mission.items.back().command, io::kMavCmdNavLand);
  // Every waypoint lands back where the plan put it, with the plan's heading.
  const io::LocalFrame local(kOrigin);
  for (std::size_t i = 0; i < flight.waypoints.size(); ++i) {
    const io::MissionItem& item = mission.items[i + 1];
    const Eigen::Vector3d enu =
        local.ToEnu({item.latitude_deg, item.longitude_deg, kOrigin.altitude_m});
    EXPECT_LT((enu.head<2>() - flight.waypoints[i].position_m.head<2>()).norm(), 1e-3);
    EXPECT_NEAR(item.altitude_m, flight.waypoints[i].position_m.z(), 1e-4);
    EXPECT_NEAR(item.params[3], CompassHeadingDeg(flight.waypoints[i].yaw_rad, frame), 1e-3);
  }
  io::WriteQgcPlan(dir / "f.plan", mission);
  const auto json = nlohmann::json::parse(io::testing::ReadFile(dir / "f.plan"));
  EXPECT_EQ(json["fileType"], "Plan");
  EXPECT_EQ(json["mission"]["firmwareType"], 12);
  EXPECT_EQ(json["mission"]["items"][1]["type"], "SimpleItem");
  EXPECT_EQ(json["mission"]["items"][1]["params"].size(), 7u);
  const io::Mission back = io::ReadQgcPlan(dir / "f.plan");
  ASSERT_EQ(back.items.size(), mission.items.size());
  for (std::size_t i = 0; i < back.items.size(); ++i) {
    EXPECT_EQ(back.items[i].command, mission.items[i].command);
    EXPECT_EQ(back.items[i].params, mission.items[i].params);
    EXPECT_EQ(back.items[i].latitude_deg, mission.items[i].latitude_deg);
    EXPECT_EQ(back.items[i].altitude_m, mission.items[i].altitude_m);
  }
}

TEST(Mission, ArduPilotGetsConditionYawBeforeEachWaypoint) {
  MissionFrame frame;
  frame.origin = kOrigin;
  frame.autopilot = io::Autopilot::kArduPilot;
  const CoverageFlight flight = SmallFlight();
  const io::Mission mission = CoverageMission(flight, 1.5, frame);
  ASSERT_EQ(mission.items.size(), 2 * flight.waypoints.size() + 2);
  for (std::size_t i = 0; i < flight.waypoints.size(); ++i) {
    const io::MissionItem& yaw = mission.items[1 + 2 * i];
    const io::MissionItem& waypoint = mission.items[2 + 2 * i];
    EXPECT_EQ(yaw.command, io::kMavCmdConditionYaw);
    EXPECT_EQ(waypoint.command, io::kMavCmdNavWaypoint);
    EXPECT_FLOAT_EQ(yaw.params[0], waypoint.params[3]);
  }
}

TEST(Mission, BadPlansAndFramesAreRefused) {
  io::testing::TempDir dir;
  io::testing::WriteFile(dir / "x.plan", "{\"fileType\": \"Fence\"}");
  EXPECT_THROW(io::ReadQgcPlan(dir / "x.plan"), InputError);
  io::testing::WriteFile(dir / "y.plan", "not json");
  EXPECT_THROW(io::ReadQgcPlan(dir / "y.plan"), InputError);
  MissionFrame frame;
  frame.origin.latitude_deg = 95;
  EXPECT_THROW(CoverageMission(SmallFlight(), 1.5, frame), InputError);
}

TEST(MissionFrameText, ParsesThePlaceOrNamesWhatIsWrong) {
  MissionFrame frame;
  frame.x_axis_heading_deg = 30;  // untouched
  MissionFrameText text;
  text.ApplyTo(frame);  // the default place
  EXPECT_DOUBLE_EQ(frame.origin.latitude_deg, 51.4865);
  EXPECT_DOUBLE_EQ(frame.origin.longitude_deg, 7.0434);
  EXPECT_EQ(frame.autopilot, io::Autopilot::kPx4);
  text = {"-33.5,151.25,12", "ardupilot"};
  text.ApplyTo(frame);
  EXPECT_DOUBLE_EQ(frame.origin.latitude_deg, -33.5);
  EXPECT_DOUBLE_EQ(frame.origin.altitude_m, 12);
  EXPECT_EQ(frame.autopilot, io::Autopilot::kArduPilot);
  EXPECT_DOUBLE_EQ(frame.x_axis_heading_deg, 30);
  for (const MissionFrameText& bad :
       {MissionFrameText{"51.4,7.0", "px4"}, MissionFrameText{"51.4,7.0,0,1", "px4"},
        MissionFrameText{"51.4,7.0,0", "apm"}}) {
    MissionFrame untouched = frame;
    try {
      bad.ApplyTo(untouched);
      ADD_FAILURE() << bad.origin << " " << bad.autopilot;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_TRUE(what.find(bad.origin) != std::string::npos ||
                  what.find(bad.autopilot) != std::string::npos)
          << what;
    }
    EXPECT_DOUBLE_EQ(untouched.origin.latitude_deg, -33.5);  // nothing half set
  }
}

}  // namespace
}  // namespace flue::plan
