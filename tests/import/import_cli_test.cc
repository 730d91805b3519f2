// The real flue binary: `flue import` exit codes, its listing, and `flue check`
// on what it wrote.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/import/import_flight.h"
#include "tests/support/flight_fixture.h"

namespace flue::import {
namespace {

using io::testing::RunShell;
using io::testing::TempDir;

std::string Flue(const std::string& args) { return std::string(FLUE_BINARY) + " -q " + args; }

TEST(ImportCli, ImportsAFlightThatFlueCheckFindsClean) {
  TempDir dir;
  testing::WriteFlightMcap(dir / "rec.mcap", {});
  testing::WriteFlightCamchain(dir / "camchain.yaml");
  const auto imported = RunShell(Flue("import " + dir / "rec.mcap" + " --out " + dir / "flight" +
                                      " --calib " + dir / "camchain.yaml"),
                                 dir);
  ASSERT_EQ(imported.exit_code, 0) << imported.out << imported.err;
  EXPECT_NE(imported.out.find("imported   12 + 12 frames (12 stereo pairs)"), std::string::npos)
      << imported.out;
  const auto check = RunShell(Flue("check " + dir / "flight" + " --json"), dir);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  const nlohmann::json report = nlohmann::json::parse(check.out);
  EXPECT_EQ(report["stereo"]["pairs"], 12);
  EXPECT_EQ(report["errors"], 0);
}

TEST(ImportCli, ListsTopicsTypesCountsRatesAndRolesAsJson) {
  TempDir dir;
  testing::McapWriterOptions no_summary;
  no_summary.summary = false;
  testing::WriteFlightMcap(dir / "rec.mcap", no_summary);
  const auto listed = RunShell(Flue("import " + dir / "rec.mcap" + " --list --json"), dir);
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  const nlohmann::json l = nlohmann::json::parse(listed.out);
  EXPECT_FALSE(l["has_summary"]);
  EXPECT_EQ(l["cam0"], "/cam0/image_raw");
  EXPECT_EQ(l["imu"], "/imu");
  EXPECT_NEAR(l["duration_s"].get<double>(), 1.3, 1e-5);
  ASSERT_EQ(l["topics"].size(), 6u);
  const nlohmann::json& imu = l["topics"][3];
  EXPECT_EQ(imu["topic"], "/imu");
  EXPECT_EQ(imu["type"], "sensor_msgs/msg/Imu");
  EXPECT_EQ(imu["messages"], 261);
  EXPECT_NEAR(imu["rate_hz"].get<double>(), 200, 1e-6);
  EXPECT_EQ(imu["role"], "imu0");
  EXPECT_FALSE(std::filesystem::exists(dir / "flight"));
  const auto text = RunShell(Flue("import " + dir / "rec.mcap" + " --list"), dir);
  EXPECT_NE(text.out.find("/diagnostics"), std::string::npos);
  EXPECT_NE(text.out.find("not imported: type diagnostic_msgs/msg/DiagnosticArray"),
            std::string::npos);
}

TEST(ImportCli, NothingUsableExitsTwoWithTheReasons) {
  TempDir dir;
  io::testing::WriteFile(dir / "rec.mcap", "not an mcap file at all");
  const auto bad = RunShell(Flue("import " + dir / "rec.mcap" + " --out " + dir / "flight"), dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("not a recording flue reads"), std::string::npos) << bad.err;

  testing::WriteFlightMcap(dir / "cut.mcap", {});
  std::filesystem::resize_file(dir / "cut.mcap", 200);  // inside the first chunk, before any image
  const auto cut = RunShell(Flue("import " + dir / "cut.mcap" + " --out " + dir / "flight"), dir);
  EXPECT_EQ(cut.exit_code, 2) << cut.out;
  EXPECT_NE(cut.err.find("nothing usable"), std::string::npos) << cut.err;
  EXPECT_NE(cut.err.find("ends at byte 200"), std::string::npos) << cut.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "flight"));
}

}  // namespace
}  // namespace flue::import
