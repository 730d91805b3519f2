// ROS 2 MCAP recordings written by @mcap/core and @foxglove/rosmsg2-serialization
// (write_mcap.mjs), imported by the flue binary: `flue check` is clean, the
// images are the source's pixels (bit-identical for lossless encodings), the
// IMU rows and both trajectories are the source's within float formatting.

#include <map>

#include <gtest/gtest.h>

#include "tests/import/writers/independent_import.h"

namespace flue::import::testing {
namespace {

using io::testing::RunShell;
using io::testing::TempDir;

struct McapCase {
  std::string options;  // write_mcap.mjs's
  Pixels pixels;
  bool summary = true;
};

// Writes, imports and compares.
void ImportAndCompare(const McapCase& c) {
  if (const std::string missing = NodeWritersMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  const std::string rec = temp / "rec.mcap";
  const auto written = RunShell(WriteMcapCommand(flight, rec, c.options), temp);
  ASSERT_EQ(written.exit_code, 0) << written.out << written.err;
  const std::string out = temp / "imported";
  const nlohmann::json s = Import(rec, out, flight, temp);
  ASSERT_FALSE(s.is_null());
  EXPECT_EQ(s["recording"]["has_summary"], c.summary);
  ExpectFaithfulImport(flight, out, s, c.pixels, temp);
}

TEST(McapWriters, ZstdChunksWithSummaryRgb8) {
  ImportAndCompare({"--compression zstd --image raw --encoding rgb8", Pixels::kExact});
}

TEST(McapWriters, Lz4ChunksWithoutSummaryBgr8) {
  ImportAndCompare(
      {"--compression lz4 --no-summary --image raw --encoding bgr8", Pixels::kExact, false});
}

TEST(McapWriters, UncompressedChunksMono8) {
  ImportAndCompare({"--compression none --image raw --encoding mono8", Pixels::kLuma});
}

TEST(McapWriters, UnchunkedMono16) {
  ImportAndCompare({"--no-chunks --image raw --encoding mono16", Pixels::kLuma16});
}

TEST(McapWriters, BayerRggb8KeepsEveryMeasuredSample) {
  ImportAndCompare({"--compression zstd --image raw --encoding bayer_rggb8", Pixels::kBayerRggb});
}

TEST(McapWriters, PngCompressedImage) {
  ImportAndCompare({"--compression lz4 --image png --encoding rgb8", Pixels::kExact});
}

TEST(McapWriters, JpegCompressedImage) {
  ImportAndCompare({"--compression zstd --image jpeg --encoding rgb8", Pixels::kLossy});
}

// The acceptance: `flue fast` on the import is `flue fast` on the flight.
TEST(McapWriters, FastGivesTheSameTrajectoryAndMeshAsTheSourceFlight) {
  if (const std::string missing = NodeWritersMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  const std::string rec = temp / "rec.mcap";
  const auto written = RunShell(WriteMcapCommand(flight, rec, "--compression zstd"), temp);
  ASSERT_EQ(written.exit_code, 0) << written.out << written.err;
  const std::string out = temp / "imported";
  ASSERT_FALSE(Import(rec, out, flight, temp).is_null());
  ExpectSameFastResult(flight, out, temp);
}

// No --calib: the camchain comes from /camN/camera_info and /tf_static.
void ExpectCalibrationFromTheBag(bool equidistant) {
  if (const std::string missing = NodeWritersMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  if (equidistant) UseEquidistantLenses(flight);
  const std::string rec = temp / "rec.mcap";
  const auto written = RunShell(WriteMcapCommand(flight, rec, "--compression zstd"), temp);
  ASSERT_EQ(written.exit_code, 0) << written.out << written.err;
  if (const std::string role = CameraInfoNotRead(rec, temp); !role.empty())
    GTEST_SKIP() << "flue import does not read sensor_msgs/CameraInfo yet: " << role;
  const std::string out = temp / "imported";
  ASSERT_FALSE(Import(rec, out, flight, temp, /*calib=*/false).is_null());
  ExpectSameCalibration(flight + "/camchain.yaml", out + "/camchain.yaml");
  ExpectCheckClean(out, temp);
}

TEST(McapWriters, CalibrationFromCameraInfoAndTfStatic) { ExpectCalibrationFromTheBag(false); }

TEST(McapWriters, EquidistantCalibrationFromCameraInfo) { ExpectCalibrationFromTheBag(true); }

// Writes the flight damaged by `options` (--truncate-at / --flip-byte-at),
// imports it; the writer's report in `damage`, the import's summary returned.
nlohmann::json ImportDamaged(const std::string& options, const TempDir& temp, std::string& flight,
                             nlohmann::json& damage) {
  flight = SimulateFlight(temp);
  const std::string rec = temp / "rec.mcap";
  const auto written = RunShell(WriteMcapCommand(flight, rec, options), temp);
  EXPECT_EQ(written.exit_code, 0) << written.out << written.err;
  if (written.exit_code != 0) return nullptr;
  damage = nlohmann::json::parse(written.out);
  return Import(rec, temp / "imported", flight, temp);
}

// Cut at half the file, inside a chunk: every message wholly before the cut is
// kept when the chunk is uncompressed; of a compressed one, at least the chunks
// before it and at most all of its own.
void ExpectCutRecordingImported(const std::string& compression) {
  if (const std::string missing = NodeWritersMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  std::string flight;
  nlohmann::json cut;
  const nlohmann::json s =
      ImportDamaged("--compression " + compression + " --truncate-at 0.5", temp, flight, cut);
  ASSERT_FALSE(s.is_null());
  EXPECT_EQ(s["recording"]["cut_at"], cut["cut_at"]) << "the report says where the file ends";
  const nlohmann::json &before = cut["messages_before_chunk"], &in = cut["messages_in_chunk"];
  const nlohmann::json& whole = cut["messages_before_cut"];
  const int kept[3] = {s["frames"][0], s["frames"][1], s["imu_rows"]};
  const char* topics[3] = {"/cam0/image_raw", "/cam1/image_raw", "/imu0"};
  for (int k = 0; k < 3; ++k) {
    if (compression == "none") {
      EXPECT_EQ(kept[k], whole[topics[k]].get<int>()) << topics[k] << " " << cut.dump();
    } else {
      EXPECT_GE(kept[k], before[topics[k]].get<int>()) << topics[k] << " " << cut.dump();
      EXPECT_LE(kept[k], before[topics[k]].get<int>() + in[topics[k]].get<int>()) << topics[k];
    }
  }
  const std::string out = temp / "imported";
  ExpectCheckClean(out, temp);
  ExpectImagesFaithful(flight, out, Pixels::kExact, std::min(kept[0], kept[1]));
  ExpectCsvRowsEqual(flight + "/mav0/imu0/data.csv", out + "/mav0/imu0/data.csv", kept[2]);
}

TEST(McapWriters, CutInsideAnUncompressedChunkKeepsEveryCompleteMessage) {
  ExpectCutRecordingImported("none");
}

TEST(McapWriters, CutInsideAZstdChunkKeepsTheChunksBeforeIt) { ExpectCutRecordingImported("zstd"); }

// One flipped byte in an uncompressed chunk: its CRC32 fails, that chunk's
// messages (and only those) are skipped, the problem names the chunk's offset.
TEST(McapWriters, ByteFlippedInAChunkSkipsThatChunkAndSaysWhere) {
  if (const std::string missing = NodeWritersMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  std::string flight;
  nlohmann::json flip;
  const nlohmann::json s =
      ImportDamaged("--compression none --flip-byte-at 0.5", temp, flight, flip);
  ASSERT_FALSE(s.is_null());
  const nlohmann::json& in = flip["messages_in_chunk"];
  EXPECT_EQ(s["frames"], nlohmann::json({20 - in["/cam0/image_raw"].get<int>(),
                                         20 - in["/cam1/image_raw"].get<int>()}));
  EXPECT_EQ(s["imu_rows"], 581 - in["/imu0"].get<int>());
  const std::string place = "byte " + std::to_string(flip["chunk_pos"].get<std::uint64_t>());
  bool named = false;
  for (const nlohmann::json& p : s["recording"]["problems"])
    named |= p["severity"] == "error" &&
             p["place"].get<std::string>().find(place) != std::string::npos &&
             p["message"].get<std::string>().find("CRC32") != std::string::npos;
  EXPECT_TRUE(named) << "no CRC32 error at " << place << ": " << s["recording"]["problems"].dump();
}

// Every topic is listed with its type and count.
TEST(McapWriters, ListsEveryTopicTheWriterWrote) {
  if (const std::string missing = NodeWritersMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  const std::string rec = temp / "rec.mcap";
  ASSERT_EQ(RunShell(WriteMcapCommand(flight, rec, "--no-summary"), temp).exit_code, 0);
  const auto listed =
      RunShell(std::string(FLUE_BINARY) + " -q import " + rec + " --list --json", temp);
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  const nlohmann::json l = nlohmann::json::parse(listed.out);
  const std::map<std::string, std::pair<std::string, int>> expected = {
      {"/cam0/camera_info", {"sensor_msgs/msg/CameraInfo", 20}},
      {"/cam0/image_raw", {"sensor_msgs/msg/Image", 20}},
      {"/cam1/camera_info", {"sensor_msgs/msg/CameraInfo", 20}},
      {"/cam1/image_raw", {"sensor_msgs/msg/Image", 20}},
      {"/filter/odom", {"nav_msgs/msg/Odometry", 291}},
      {"/imu0", {"sensor_msgs/msg/Imu", 581}},
      {"/laser/pose", {"geometry_msgs/msg/PoseStamped", 291}},
      {"/tf_static", {"tf2_msgs/msg/TFMessage", 1}},
  };
  ASSERT_EQ(l["topics"].size(), expected.size()) << l.dump(2);
  for (const nlohmann::json& t : l["topics"]) {
    const auto it = expected.find(t["topic"]);
    ASSERT_NE(it, expected.end()) << t.dump();
    EXPECT_EQ(t["type"], it->second.first);
    EXPECT_EQ(t["messages"], it->second.second) << t["topic"];
  }
  EXPECT_EQ(l["cam0"], "/cam0/image_raw");
  EXPECT_EQ(l["cam1"], "/cam1/image_raw");
  EXPECT_EQ(l["imu"], "/imu0");
  EXPECT_NEAR(l["duration_s"].get<double>(), 2.9, 1e-9);
}

}  // namespace
}  // namespace flue::import::testing
