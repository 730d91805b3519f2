// flue landing and the missions that end with it (issue 25): an elevation map from the
// simulator's floor, the spot, a reinspection and a coverage mission that descend to it and
// land, the plan's items accepted by the node-mavlink fake vehicle.

#include <cmath>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/elevation_grid.h"
#include "io/mesh.h"
#include "io/mission.h"
#include "simulation/floor_scene.h"
#include "tests/support/fake_vehicle.h"
#include "tests/support/flight_fixture.h"

namespace flue::app {
namespace {

using io::testing::TempDir;
using Result = io::testing::CommandResult;

Result Flue(const std::string& args, const TempDir& temp) {
  return io::testing::RunShell(std::string(FLUE_BINARY) + " " + args, temp);
}

// The simulator's chimney floor as a measured map: the wall unmeasured.
io::ElevationGrid FloorMap(const sim::FloorScene& scene) {
  io::ElevationGrid g = scene.TrueHeightMap(0.05);
  for (std::size_t k = 0; k < g.height_m.size(); ++k) {
    if (!std::isfinite(g.height_m[k])) {
      g.height_m[k] = std::numeric_limits<float>::quiet_NaN();
      g.variance_m2[k] = g.height_m[k];
      g.observations[k] = 0;
    }
  }
  return g;
}

TEST(LandingCli, SpotIsSafeAndTheReinspectionLandsThere) {
  TempDir temp;
  sim::FloorSceneOptions so;  // 2 m chimney floor, inside the planner's default 2.75 m chimney
  const sim::FloorScene scene(so, 5);
  const io::ElevationGrid map = FloorMap(scene);
  io::WriteElevationGrid(temp / "elev", map);
  const auto truth = sim::TrueSafeMask(scene.TrueHeightMap(0.05), sim::SafetyCriteria{});

  Eigen::Vector3d spot;
  for (const char* method : {"shiftbox", "forster", "plane"}) {  // plane last: the mission's spot
    const Result r = Flue("landing " + (temp / "elev") + " --radius 0.25 --method " + method +
                              " --out " + (temp / "land"),
                          temp);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("landing spot"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(io::testing::ReadFile(temp / "land/landing.json"));
    ASSERT_TRUE(j["found"].get<bool>()) << j.dump();
    spot = {j["spot_m"][0].get<double>(), j["spot_m"][1].get<double>(),
            j["spot_m"][2].get<double>()};
    const Eigen::Vector2i cell = map.CellOf(spot.head<2>());
    EXPECT_EQ(truth[map.Index(cell.x(), cell.y())], 1) << method << " " << spot.transpose();
    for (const char* f : {"landing.png", "safe_mask.tif", "cost.tif"})
      EXPECT_TRUE(std::filesystem::exists(temp.path() / "land" / f)) << f;
  }

  io::testing::WriteFile(temp / "d.json",
                         "{\"defects\": [{\"id\": 3, \"position_m\": [2.7, 0.0, 5.0]},"
                         " {\"id\": 8, \"position_m\": [0.0, -2.7, 9.0]}]}");
  const Result plan = Flue("plan reinspect " + (temp / "d.json") + " --out " + (temp / "r") +
                               " --landing " + (temp / "land") + " --vehicle " + FLUE_VEHICLE,
                           temp);
  ASSERT_EQ(plan.exit_code, 0) << plan.err << plan.out;
  EXPECT_NE(plan.out.find("ends with NAV_LAND"), std::string::npos) << plan.out;
  const io::Mission m = io::ReadQgcPlan(temp / "r/reinspect.plan");
  // takeoff, start, 2 poses, above the spot, the descent's start, land
  ASSERT_EQ(m.items.size(), 7u);
  const io::MissionItem& land = m.items.back();
  EXPECT_EQ(land.command, io::kMavCmdNavLand);
  EXPECT_NEAR(land.altitude_m, spot.z(), 1e-4);
  const io::MissionItem& descent = m.items[m.items.size() - 2];
  EXPECT_EQ(descent.command, io::kMavCmdNavWaypoint);
  EXPECT_NEAR(descent.altitude_m, spot.z() + 1.0, 1e-4);
  EXPECT_NEAR(descent.latitude_deg, land.latitude_deg, 1e-9);
  EXPECT_NEAR(descent.longitude_deg, land.longitude_deg, 1e-9);
  // Above the spot at the last pose's altitude first.
  EXPECT_NEAR(m.items[m.items.size() - 3].altitude_m, m.items[m.items.size() - 4].altitude_m, 1e-4);
  const auto summary = nlohmann::json::parse(io::testing::ReadFile(temp / "r/reinspection.json"));
  EXPECT_TRUE(summary["clearance"]["kept"].get<bool>()) << summary["clearance"].dump();
  EXPECT_DOUBLE_EQ(summary["clearance"]["required_m"].get<double>(), 0.5);  // the profile's

  if (!io::testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  io::testing::FakeVehicle vehicle({}, temp / "stored.json");
  ASSERT_TRUE(vehicle.ready());
  const Result up =
      Flue("mission upload " + (temp / "r/reinspect.plan") + " --to " + vehicle.address(), temp);
  ASSERT_EQ(up.exit_code, 0) << up.err;
  const auto stored = nlohmann::json::parse(io::testing::ReadFile(temp / "stored.json"));
  ASSERT_EQ(stored.size(), m.items.size());
  EXPECT_EQ(stored.back()["command"], io::kMavCmdNavLand);
}

// The end-to-end check: a reinspection planned from a small review project (the
// mock-up's simulated wall) lands at the spot `flue landing` chose on its floor, and the
// node-mavlink fake vehicle accepts it.
TEST(LandingCli, ProjectReinspectionEndsWithLandAtTheSpot) {
  TempDir temp;
  ASSERT_EQ(Flue("-q simulate --preset mockup --out " + (temp / "f") +
                     " --frames 2 --size 64x40 --mesh-spacing 0.05",
                 temp)
                .exit_code,
            0);
  ASSERT_EQ(Flue("-q unwrap " + (temp / "f/ground_truth/mesh.ply") + " --out " + (temp / "w") +
                     " --mm-per-px 20 --no-dzi",
                 temp)
                .exit_code,
            0);
  const std::string db = temp / "project.db";
  ASSERT_EQ(Flue("project " + db + " --wall " + (temp / "w"), temp).exit_code, 0);
  ASSERT_EQ(
      Flue("defects add " + db + " --u 2.0 --v 2.0 --category crack --severity 4", temp).exit_code,
      0);
  sim::FloorSceneOptions so;  // the mock-up's 1.8 m floor
  so.chimney_radius_m = 1.6;
  so.size_m = 3.6;
  const sim::FloorScene scene(so, 9);
  io::WriteElevationGrid(temp / "elev", FloorMap(scene));
  ASSERT_EQ(Flue("-q landing " + (temp / "elev") + " --out " + (temp / "land"), temp).exit_code, 0);
  const auto spot = nlohmann::json::parse(io::testing::ReadFile(temp / "land/landing.json"));
  ASSERT_TRUE(spot["found"].get<bool>()) << spot.dump();
  const Result plan =
      Flue("-q plan reinspect " + db + " --out " + (temp / "r") +
               " --octagonal --standoff 1.0 --margin 0.4 --start 0,0,0.5 --landing " +
               (temp / "land") + " --vehicle " + FLUE_VEHICLE + " --clearance 0.1",
           temp);
  ASSERT_EQ(plan.exit_code, 0) << plan.err << plan.out;
  const io::Mission m = io::ReadQgcPlan(temp / "r/reinspect.plan");
  ASSERT_GE(m.items.size(), 5u);
  EXPECT_EQ(m.items.back().command, io::kMavCmdNavLand);
  EXPECT_NEAR(m.items.back().altitude_m, spot["spot_m"][2].get<double>(), 1e-4);
  if (!io::testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  io::testing::FakeVehicle vehicle({}, temp / "stored.json");
  ASSERT_TRUE(vehicle.ready());
  ASSERT_EQ(
      Flue("mission upload " + (temp / "r/reinspect.plan") + " --to " + vehicle.address(), temp)
          .exit_code,
      0);
  const auto stored = nlohmann::json::parse(io::testing::ReadFile(temp / "stored.json"));
  ASSERT_EQ(stored.size(), m.items.size());
  EXPECT_EQ(stored.back()["command"], io::kMavCmdNavLand);
}

// `flue landing FLIGHT`: the flight's down camera mapped first (into OUT/elevation, as
// `flue elevation` maps it), then the spot on that map: the same spot as the two commands.
TEST(LandingCli, AFlightIsMappedFirstThenLandedOn) {
  TempDir temp;
  ASSERT_EQ(Flue("-q simulate --floor chimney --frames 30 --seed 5 --out " + (temp / "f"), temp)
                .exit_code,
            0);
  const Result one = Flue("landing " + (temp / "f") + " --out " + (temp / "one"), temp);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_NE(one.out.find("elevation: 30 frames"), std::string::npos) << one.out;
  EXPECT_TRUE(std::filesystem::exists(temp / "one/elevation/elevation.json"));
  ASSERT_EQ(Flue("-q elevation " + (temp / "f") + " --out " + (temp / "e"), temp).exit_code, 0);
  ASSERT_EQ(Flue("landing " + (temp / "e") + " --out " + (temp / "two"), temp).exit_code, 0);
  const auto a = nlohmann::json::parse(io::testing::ReadFile(temp / "one/landing.json"));
  const auto b = nlohmann::json::parse(io::testing::ReadFile(temp / "two/landing.json"));
  ASSERT_TRUE(a["found"].get<bool>()) << a.dump();
  EXPECT_EQ(a["spot_m"], b["spot_m"]);
  EXPECT_EQ(a["safe_cells"], b["safe_cells"]);
}

TEST(LandingCli, NoSafeSpotIsSaidAndNoMissionLandsThere) {
  TempDir temp;
  io::ElevationGrid rough = io::ElevationGrid::Unmeasured(30, 30, 0.05, {-0.75, -0.75});
  for (std::size_t k = 0; k < rough.height_m.size(); ++k) {
    rough.height_m[k] = 0.2f * static_cast<float>((k * 7919) % 13) / 13;
    rough.variance_m2[k] = 1e-5f;
    rough.observations[k] = 3;
  }
  io::WriteElevationGrid(temp / "rough", rough);
  const Result r = Flue("landing " + (temp / "rough") + " --out " + (temp / "l"), temp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("no safe spot"), std::string::npos) << r.out;
  io::testing::WriteFile(temp / "d.json",
                         "{\"defects\": [{\"id\": 3, \"position_m\": [2.7, 0.0, 5.0]}]}");
  const Result plan = Flue("plan reinspect " + (temp / "d.json") + " --out " + (temp / "r") +
                               " --landing " + (temp / "l"),
                           temp);
  EXPECT_EQ(plan.exit_code, 2);
  EXPECT_NE(plan.err.find("no safe spot"), std::string::npos) << plan.err;
}

TEST(LandingCli, CoverageIsBoundByTheVehicleAndEndsWithLand) {
  TempDir temp;
  const Result r = Flue("plan coverage --out " + (temp / "c") +
                            " --height 20 --land 0.5,-0.25 --vehicle " + FLUE_VEHICLE,
                        temp);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto j = nlohmann::json::parse(io::testing::ReadFile(temp / "c/coverage.json"));
  // 4 ms exposure at 1150 px and a 1.5 m standoff in a 2.75 m chimney: 1 px of blur allows
  // 0.119 rad/s, below the profile's 45 deg/s and the overlap's bound.
  EXPECT_EQ(j["speed_bound"], "motion blur");
  EXPECT_NEAR(j["blur_px"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j["yaw_rate_deg_s"].get<double>(), 1.5 / (2.75 * 1150 * 0.004) * 180 / M_PI, 1e-6);
  ASSERT_GE(j["flights"].size(), 1u);
  for (const auto& f : j["flights"]) {
    // The helix at 1.5 m standoff less the 0.25 m cage; the descent inside it.
    EXPECT_NEAR(f["clearance"]["min_m"].get<double>(), 1.25, 0.02) << f["clearance"].dump();
    EXPECT_TRUE(f["clearance"]["kept"].get<bool>());
  }
  const io::Mission m = io::ReadQgcPlan(temp / "c/flight_01.plan");
  ASSERT_GE(m.items.size(), 4u);
  EXPECT_EQ(m.items.back().command, io::kMavCmdNavLand);
  EXPECT_NEAR(m.items.back().altitude_m, 0, 1e-6);
  EXPECT_NEAR(m.items[m.items.size() - 2].altitude_m, 1.0, 1e-6);
  // A ladder 0.3 m off the wall (points in the chimney frame): the helix passes it 1.2 m
  // away, the cage's edge 0.95 m.
  io::Mesh ladder;
  for (int k = 0; k <= 400; ++k) {
    const double z = 0.05 * k, r = 2.75 + (2.2 - 2.75) * z / 20 - 0.3;
    ladder.vertices.emplace_back(static_cast<float>(r), 0.0f, static_cast<float>(z));
  }
  io::WritePly(temp / "ladder.ply", ladder);
  const Result near = Flue("plan coverage --out " + (temp / "l") + " --height 20 --vehicle " +
                               FLUE_VEHICLE + " --obstacles " + (temp / "ladder.ply"),
                           temp);
  ASSERT_EQ(near.exit_code, 0) << near.err << near.out;
  const auto nj = nlohmann::json::parse(io::testing::ReadFile(temp / "l/coverage.json"));
  EXPECT_NEAR(nj["flights"][0]["clearance"]["min_m"].get<double>(), 0.95, 0.03);
  EXPECT_EQ(nj["flights"][0]["clearance"]["nearest"], "obstacle point");
  // A clearance the helix cannot keep is reported and fails the command.
  const Result tight =
      Flue("plan coverage --out " + (temp / "t") + " --height 20 --clearance 2", temp);
  EXPECT_EQ(tight.exit_code, 1);
  EXPECT_NE(tight.out.find("BREAKS"), std::string::npos) << tight.out;
}

}  // namespace
}  // namespace flue::app
