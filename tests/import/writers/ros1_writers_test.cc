// ROS 1 bags (format 2.0) written by Debian's python3-rosbag (write_ros1_bag.py),
// imported by the flue binary: whole bags of each chunk compression, a bag
// without its index (read sequentially) and bags cut off mid-chunk (every
// complete message before the cut kept, the cut reported). Skipped while
// `flue import X.bag --list` says it does not read ROS 1 bags.

#include <filesystem>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "tests/import/writers/independent_import.h"

namespace flue::import::testing {
namespace {

using io::testing::RunShell;
using io::testing::TempDir;

// Writes `rec` with `options` (the writer's JSON line for a damaged bag in
// `report`); `unsupported` gets why flue cannot read it yet, if so.
void WriteBag(const std::string& flight, const std::string& rec, const std::string& options,
              const TempDir& temp, nlohmann::json* report, std::string* unsupported) {
  const auto written = RunShell(WriteRos1BagCommand(flight, rec, options), temp);
  ASSERT_EQ(written.exit_code, 0) << written.out << written.err;
  if (report) *report = nlohmann::json::parse(written.out);
  if (const auto reason = FormatNotSupported(rec, temp))
    *unsupported = "flue import does not read ROS 1 bags yet: " + *reason;
}

void ImportAndCompare(const std::string& options, Pixels pixels) {
  if (const std::string missing = RosbagWriterMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  const std::string rec = temp / "rec.bag";
  std::string unsupported;
  WriteBag(flight, rec, options, temp, nullptr, &unsupported);
  if (::testing::Test::HasFailure()) return;
  if (!unsupported.empty()) GTEST_SKIP() << unsupported;
  const std::string out = temp / "imported";
  ExpectFaithfulImport(flight, out, Import(rec, out, flight, temp), pixels, temp);
}

TEST(Ros1Writers, UncompressedChunksRgb8) {
  ImportAndCompare("--compression none --image raw --encoding rgb8", Pixels::kExact);
}

TEST(Ros1Writers, Bz2ChunksPngCompressedImage) {
  ImportAndCompare("--compression bz2 --image png --encoding rgb8", Pixels::kExact);
}

TEST(Ros1Writers, Lz4ChunksMono8) {
  ImportAndCompare("--compression lz4 --image raw --encoding mono8", Pixels::kLuma);
}

TEST(Ros1Writers, BayerRggb8KeepsEveryMeasuredSample) {
  ImportAndCompare("--compression lz4 --image raw --encoding bayer_rggb8", Pixels::kBayerRggb);
}

TEST(Ros1Writers, JpegCompressedImage) {
  ImportAndCompare("--compression none --image jpeg --encoding bgr8", Pixels::kLossy);
}

// The acceptance: `flue fast` on the import is `flue fast` on the flight.
TEST(Ros1Writers, FastGivesTheSameTrajectoryAndMeshAsTheSourceFlight) {
  if (const std::string missing = RosbagWriterMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  const std::string rec = temp / "rec.bag";
  std::string unsupported;
  WriteBag(flight, rec, "--compression lz4 --image png", temp, nullptr, &unsupported);
  if (HasFailure()) return;
  if (!unsupported.empty()) GTEST_SKIP() << unsupported;
  const std::string out = temp / "imported";
  ASSERT_FALSE(Import(rec, out, flight, temp).is_null());
  ExpectSameFastResult(flight, out, temp);
}

// No --calib: the camchain comes from /camN/camera_info (equidistant lenses
// here) and the latched /tf_static.
TEST(Ros1Writers, EquidistantCalibrationFromCameraInfoAndTfStatic) {
  if (const std::string missing = RosbagWriterMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  UseEquidistantLenses(flight);
  const std::string rec = temp / "rec.bag";
  std::string unsupported;
  WriteBag(flight, rec, "--compression bz2", temp, nullptr, &unsupported);
  if (HasFailure()) return;
  if (!unsupported.empty()) GTEST_SKIP() << unsupported;
  if (const std::string role = CameraInfoNotRead(rec, temp); !role.empty())
    GTEST_SKIP() << "flue import does not read sensor_msgs/CameraInfo yet: " << role;
  const std::string out = temp / "imported";
  ASSERT_FALSE(Import(rec, out, flight, temp, /*calib=*/false).is_null());
  ExpectSameCalibration(flight + "/camchain.yaml", out + "/camchain.yaml");
  ExpectCheckClean(out, temp);
}

// `flue import --list` says what Debian's `rosbag info` says of the same bag:
// the topics, their types (ROS 1 or ROS 2 spelling) and counts, the time span.
TEST(Ros1Writers, ListingAgreesWithRosbagInfo) {
  if (const std::string missing = RosbagWriterMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  const std::string rec = temp / "rec.bag";
  std::string unsupported;
  WriteBag(flight, rec, "--compression bz2 --image jpeg", temp, nullptr, &unsupported);
  if (HasFailure()) return;
  if (!unsupported.empty()) GTEST_SKIP() << unsupported;
  const auto info = RunShell("/usr/bin/python3 /usr/bin/rosbag info --yaml " + rec, temp);
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const YAML::Node peer = YAML::Load(info.out);
  const auto listed =
      RunShell(std::string(FLUE_BINARY) + " -q import " + rec + " --list --json", temp);
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  const nlohmann::json l = nlohmann::json::parse(listed.out);
  EXPECT_NEAR(l["start_ns"].get<double>() * 1e-9, peer["start"].as<double>(), 1e-6);
  EXPECT_NEAR(l["end_ns"].get<double>() * 1e-9, peer["end"].as<double>(), 1e-6);
  ASSERT_EQ(l["topics"].size(), peer["topics"].size()) << listed.out << info.out;
  for (const YAML::Node& t : peer["topics"]) {
    const std::string topic = t["topic"].as<std::string>();
    const nlohmann::json* ours = nullptr;
    for (const nlohmann::json& o : l["topics"])
      if (o["topic"] == topic) ours = &o;
    ASSERT_NE(ours, nullptr) << topic << " not listed";
    std::string type = (*ours)["type"];
    if (const auto msg = type.find("/msg/"); msg != std::string::npos) type.erase(msg, 4);
    EXPECT_EQ(type, t["type"].as<std::string>()) << topic;
    EXPECT_EQ((*ours)["messages"], t["messages"].as<int>()) << topic;
  }
}

TEST(Ros1Writers, BagWithoutIndexIsReadSequentially) {
  if (const std::string missing = RosbagWriterMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  const std::string rec = temp / "rec.bag";
  nlohmann::json report;
  std::string unsupported;
  WriteBag(flight, rec, "--compression lz4 --no-index", temp, &report, &unsupported);
  if (HasFailure()) return;
  if (!unsupported.empty()) GTEST_SKIP() << unsupported;
  EXPECT_EQ(report["messages"]["/cam0/image_raw"], 20);
  EXPECT_EQ(std::filesystem::file_size(rec), report["cut_at"].get<std::uintmax_t>());
  const std::string out = temp / "imported";
  const nlohmann::json s = Import(rec, out, flight, temp);
  ASSERT_FALSE(s.is_null());
  // Every message is there; the missing index may be reported, but only as a warning.
  for (const nlohmann::json& p : s["recording"]["problems"]) EXPECT_EQ(p["severity"], "warning");
  EXPECT_EQ(s["frames"], nlohmann::json({20, 20}));
  EXPECT_EQ(s["imu_rows"], 581);
  EXPECT_EQ(s["poses"], 291);
  ExpectCheckClean(out, temp);
  ExpectImagesFaithful(flight, out, Pixels::kExact);
  ExpectCsvRowsEqual(flight + "/mav0/imu0/data.csv", out + "/mav0/imu0/data.csv");
  ExpectCsvRowsEqual(OdomSource(flight), out + "/trajectories/filter_odom.csv");
}

// Cut at half the chunks' bytes: the writer reports the messages wholly before
// the cut (in the cut chunk too when it is uncompressed: its records are plain)
// and those of the chunks before it.
void ExpectCutBagImported(const std::string& compression) {
  if (const std::string missing = RosbagWriterMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  const std::string rec = temp / "rec.bag";
  nlohmann::json cut;
  std::string unsupported;
  WriteBag(flight, rec, "--compression " + compression + " --truncate-at 0.5", temp, &cut,
           &unsupported);
  if (::testing::Test::HasFailure()) return;
  if (!unsupported.empty()) GTEST_SKIP() << unsupported;
  const std::string out = temp / "imported";
  const nlohmann::json s = Import(rec, out, flight, temp);
  ASSERT_FALSE(s.is_null());
  EXPECT_EQ(s["recording"]["cut_at"], cut["cut_at"]) << "the report says where the bag ends";
  const nlohmann::json& whole =
      compression == "none" ? cut["messages_before_cut"] : cut["messages_before_chunk"];
  const int frames0 = whole["/cam0/image_raw"], frames1 = whole["/cam1/image_raw"];
  EXPECT_EQ(s["frames"], nlohmann::json({frames0, frames1})) << cut.dump();
  EXPECT_EQ(s["imu_rows"], whole["/imu0"]) << cut.dump();
  EXPECT_EQ(s["poses"], whole["/laser/pose"]) << cut.dump();
  ExpectCheckClean(out, temp);
  ExpectImagesFaithful(flight, out, Pixels::kExact, std::min(frames0, frames1));
  ExpectCsvRowsEqual(flight + "/mav0/imu0/data.csv", out + "/mav0/imu0/data.csv",
                     whole["/imu0"].get<int>());
  ExpectCsvRowsEqual(flight + "/poses.csv", out + "/poses.csv", whole["/laser/pose"].get<int>());
}

TEST(Ros1Writers, CutInsideAnUncompressedChunkKeepsEveryCompleteMessage) {
  ExpectCutBagImported("none");
}

TEST(Ros1Writers, CutInsideAnLz4ChunkKeepsTheChunksBeforeIt) { ExpectCutBagImported("lz4"); }

}  // namespace
}  // namespace flue::import::testing
