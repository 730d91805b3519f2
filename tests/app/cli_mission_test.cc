// flue mission upload as a user meets it: against misbehaving vehicles (the
// node-mavlink fake) it ends with exit code 1 and says why; signing by key file.

#include <gtest/gtest.h>

#include "tests/support/fake_vehicle.h"
#include "tests/support/flight_fixture.h"

namespace flue::app {
namespace {

using io::testing::TempDir;
using Result = io::testing::CommandResult;

Result Flue(const std::string& args, const TempDir& temp) {
  return io::testing::RunShell(std::string(FLUE_BINARY) + " " + args, temp);
}

// A three-waypoint plan made by flue itself.
std::string Plan(const TempDir& temp) {
  io::testing::WriteFile(temp / "d.json",
                         "{\"defects\": [{\"id\": 3, \"position_m\": [2.7, 0.0, 5.0]}]}");
  EXPECT_EQ(
      Flue("-q plan reinspect " + (temp / "d.json") + " --out " + (temp / "r"), temp).exit_code, 0);
  return temp / "r/reinspect.plan";
}

Result UploadTo(const std::vector<std::string>& vehicle_args, const std::string& flags) {
  TempDir temp;
  const std::string plan = Plan(temp);
  io::testing::FakeVehicle vehicle(vehicle_args, temp / "stored.json");
  EXPECT_TRUE(vehicle.ready());
  const Result r =
      Flue("-q mission upload " + plan + " --to " + vehicle.address() + " " + flags, temp);
  EXPECT_FALSE(std::filesystem::exists(temp / "stored.json")) << "the vehicle stored a mission";
  return r;
}

TEST(CliMission, HeartbeatOnlyVehicleEndsTheUpload) {
  if (!io::testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  // A HEARTBEAT every 50 ms, flue waiting 200 ms per reply: before, each one
  // restarted the wait and the upload never ended.
  const Result r = UploadTo({"--mode", "heartbeat"}, "--timeout-ms 200 --retries 2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no answer from system 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("HEARTBEAT"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing was uploaded"), std::string::npos) << r.err;
}

TEST(CliMission, VehicleRequestingItemZeroForeverEndsTheUpload) {
  if (!io::testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  const Result r = UploadTo({"--mode", "loop0"}, "--max-no-progress 20");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("20 messages in a row from system 1 brought no progress (the last: a "
                       "request for item 0 again)"),
            std::string::npos)
      << r.err;
}

TEST(CliMission, DeadlineEndsASlowUpload) {
  if (!io::testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  const Result r = UploadTo({"--delay-ms", "400", "--retry-ms", "60000"}, "--deadline-s 1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not done within the deadline of 1 s"), std::string::npos) << r.err;
}

TEST(CliMission, SignedUploadWithAKeyFile) {
  if (!io::testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  TempDir temp;
  const std::string plan = Plan(temp);
  // The passphrase's SHA-256 (as Mission Planner and MAVProxy derive keys).
  io::testing::WriteFile(temp / "pass.txt", "chimney 7\n");
  const std::string key = "f8a2d2f8c1d6ef4b0f1ea6b3e8a5bd4bd04e1c1bfd2b8ffb7a8b1c27fd8d1d4b";
  io::testing::WriteFile(temp / "other.key", key);
  const Result hash = io::testing::RunShell("printf 'chimney 7' | sha256sum", temp);
  const std::string hex = hash.out.substr(0, 64);
  io::testing::FakeVehicle vehicle({"--signing-key", hex}, temp / "stored.json");
  ASSERT_TRUE(vehicle.ready());
  const std::string upload = "-q mission upload " + plan + " --to " + vehicle.address() +
                             " --timeout-ms 100 --retries 1 --signing-key ";
  const Result wrong = Flue(upload + (temp / "other.key"), temp);
  EXPECT_EQ(wrong.exit_code, 1) << wrong.err;
  EXPECT_NE(wrong.err.find("no answer from system 1"), std::string::npos) << wrong.err;
  EXPECT_FALSE(std::filesystem::exists(temp / "stored.json"));
  const Result ok = Flue(upload + (temp / "pass.txt"), temp);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(std::filesystem::exists(temp / "stored.json"));
  const Result missing = Flue(upload + (temp / "nonexistent.key"), temp);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nonexistent.key"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace flue::app
