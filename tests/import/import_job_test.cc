#include "pipeline/import_job.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "io/dataset.h"
#include "io/error.h"
#include "io/flight_check.h"
#include "io/pose_file.h"
#include "io/text_lines.h"
#include "tests/import/import_flight.h"
#include "tests/support/flight_fixture.h"

namespace flue::pipeline {
namespace {

namespace fs = std::filesystem;
using import::testing::Compression;
using import::testing::FlightRecording;
using import::testing::McapWriterOptions;

struct Imported {
  FlightRecording rec;
  ImportJobSummary summary;
};

Imported Import(const io::testing::TempDir& dir, const McapWriterOptions& mcap,
                import::testing::MessageEdit edit = nullptr, std::uint64_t cut_at = 0) {
  Imported out;
  out.rec = import::testing::WriteFlightMcap(dir / "rec.mcap", mcap, edit);
  if (cut_at > 0) fs::resize_file(dir / "rec.mcap", cut_at);
  import::testing::WriteFlightCamchain(dir / "camchain.yaml");
  ImportJobOptions options;
  options.calibration_path = dir / "camchain.yaml";
  out.summary = RunImportJob(dir / "rec.mcap", dir / "flight", options);
  return out;
}

const ImportTopic& Topic(const ImportJobSummary& s, const std::string& name) {
  for (const ImportTopic& t : s.recording.topics)
    if (t.topic == name) return t;
  throw std::runtime_error("no topic " + name);
}

bool AnyProblem(const ImportJobSummary& s, const std::string& a, const std::string& b) {
  for (const io::Problem& p : s.recording.problems.items())
    if (p.ToString().find(a) != std::string::npos && p.ToString().find(b) != std::string::npos)
      return true;
  return false;
}

class ImportLayout : public ::testing::TestWithParam<std::tuple<bool, Compression, bool>> {};

TEST_P(ImportLayout, FlightLoadsChecksCleanAndHoldsTheExactPixels) {
  io::testing::TempDir dir;
  McapWriterOptions mcap;
  std::tie(mcap.chunked, mcap.compression, mcap.summary) = GetParam();
  const Imported imp = Import(dir, mcap);
  const ImportJobSummary& s = imp.summary;
  EXPECT_EQ(s.recording.cam0, "/cam0/image_raw");
  EXPECT_EQ(s.recording.cam1, "/cam1/image_raw");
  EXPECT_EQ(s.recording.imu, "/imu");
  EXPECT_EQ(s.recording.poses, "/odom");  // lexically first pose topic
  EXPECT_EQ(s.recording.has_summary, mcap.summary);
  EXPECT_EQ(s.frames0, 12u);
  EXPECT_EQ(s.frames1, 12u);
  EXPECT_EQ(s.stereo_pairs, 12u);
  EXPECT_EQ(s.imu_rows, imp.rec.imu);
  EXPECT_EQ(s.poses, imp.rec.poses);
  EXPECT_EQ(s.trajectory_files,
            (std::vector<std::string>{"trajectories/vehicle_pose.csv", "trajectories/odom.csv"}));
  EXPECT_EQ(s.recording.problems.CountErrors(), 0u) << s.recording.problems.items()[0].ToString();
  const ImportTopic& diag = Topic(s, "/diagnostics");
  EXPECT_EQ(diag.messages, 5u);  // every 250 ms over 1.3 s
  EXPECT_EQ(diag.imported, 0u);
  EXPECT_NE(diag.role.find("not one flue reads"), std::string::npos) << diag.role;
  EXPECT_NEAR(Topic(s, "/cam1/image_raw").rate_hz, 10, 1e-9);
  EXPECT_FALSE(fs::exists(dir / "flight/.import"));

  io::DatasetOptions d;
  d.root = dir / "flight";
  const io::Dataset flight = io::LoadDataset(d);
  ASSERT_EQ(flight.cameras.size(), 2u);
  EXPECT_EQ(flight.stereo_pairs.size(), 12u);
  EXPECT_EQ(flight.trajectory.size(), imp.rec.poses);
  import::testing::ExpectExactFrames(flight, imp.rec.cam0_bgr, imp.rec.cam0_ns, imp.rec.cam1_bgr,
                                     imp.rec.cam1_ns);
  io::FlightCheckOptions check;
  check.dataset = d;
  check.decode_images = true;
  const io::FlightReport report = io::CheckFlight(check);
  EXPECT_EQ(report.problems.CountErrors(), 0u) << report.problems.items()[0].ToString();
  EXPECT_EQ(report.frames_without_pose, 0u);
  const io::Trajectory vehicle = io::ReadPoseFile(dir / "flight/trajectories/vehicle_pose.csv");
  EXPECT_EQ(vehicle.size(), imp.rec.poses);
  EXPECT_NEAR(vehicle.poses()[5].world_from_body.translation().x(), std::cos(0.0), 1e-12);
  const std::string imu = io::testing::ReadFile(dir / "flight/mav0/imu0/data.csv");
  EXPECT_NE(imu.find("\n" + std::to_string(import::testing::kStartNs) + ",0,0.2,-0.3,0.1,9.81,0\n"),
            std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Layouts, ImportLayout,
                         ::testing::Values(std::make_tuple(true, Compression::kZstd, true),
                                           std::make_tuple(true, Compression::kLz4, false),
                                           std::make_tuple(true, Compression::kNone, true),
                                           std::make_tuple(false, Compression::kNone, false)));

TEST(Import, CutMidChunkKeepsTheCompleteMessagesAndSaysWhere) {
  io::testing::TempDir probe;
  McapWriterOptions mcap;
  mcap.chunk_bytes = 20 << 10;
  const auto chunks = import::testing::WriteFlightMcap(probe / "rec.mcap", mcap).chunks;
  ASSERT_GT(chunks.size(), 6u);
  const std::uint64_t cut = chunks[5].offset + chunks[5].length / 2;
  io::testing::TempDir dir;
  const Imported imp = Import(dir, mcap, nullptr, cut);
  const ImportJobSummary& s = imp.summary;
  ASSERT_TRUE(s.recording.cut_at);
  EXPECT_EQ(*s.recording.cut_at, cut);
  EXPECT_TRUE(AnyProblem(s, "byte " + std::to_string(chunks[5].offset),
                         "ends at byte " + std::to_string(cut)));
  EXPECT_GT(s.frames0, 0u);
  EXPECT_LT(s.frames0, 12u);
  io::DatasetOptions d;
  d.root = dir / "flight";
  EXPECT_EQ(io::LoadDataset(d).cameras[0].frames.size(), s.frames0);
}

TEST(Import, BadImageAndBackwardsStampAreNamedByTopicAndIndexAndSkipped) {
  io::testing::TempDir dir;
  const Imported imp = Import(dir, McapWriterOptions{},
                              [](const std::string& topic, int i, import::testing::Bytes& m) {
                                // CDR body: sec 0, nanosec 4, frame_id 8..19, pad, height 20, width
                                // 24 (+4 header).
                                if (topic == "/cam0/image_raw" && i == 3)
                                  m[4 + 24] = 99;  // width 64 -> 99: step too small
                                if (topic == "/cam1/image_raw" && i == 5)
                                  m[4 + 3] -= 1;  // sec's high byte: 2^24 s earlier
                              });
  const ImportJobSummary& s = imp.summary;
  EXPECT_EQ(s.frames0, 11u);
  EXPECT_EQ(s.frames1, 11u);
  EXPECT_TRUE(AnyProblem(s, "/cam0/image_raw message 3", "step 192 is less than 297 bytes"));
  EXPECT_TRUE(AnyProblem(s, "/cam1/image_raw message 5", "timestamps going backwards"));
  EXPECT_EQ(Topic(s, "/cam0/image_raw").skipped, 1u);
  EXPECT_EQ(s.stereo_pairs, 10u);
  EXPECT_EQ(s.unpaired0 + s.unpaired1, 2u);
  io::DatasetOptions d;
  d.root = dir / "flight";
  EXPECT_NO_THROW(io::LoadDataset(d));
}

TEST(Import, BadCrcSkipsTheChunkAndTheRestIsImported) {
  io::testing::TempDir dir;
  McapWriterOptions mcap;
  mcap.compression = Compression::kNone;  // a flipped byte still decompresses: the CRC finds it
  mcap.chunk_bytes = 20 << 10;
  const FlightRecording rec = import::testing::WriteFlightMcap(dir / "rec.mcap", mcap);
  std::size_t total = 0;
  for (const ImportTopic& t : ListRecording(dir / "rec.mcap", {}).topics) total += t.messages;
  auto bytes = import::testing::ReadBytes(dir / "rec.mcap");
  bytes[rec.chunks[2].records_offset + 100] ^= 0xff;
  import::testing::WriteBytes(dir / "rec.mcap", bytes);
  const ImportJobSummary s = RunImportJob(dir / "rec.mcap", dir / "flight", {});
  EXPECT_TRUE(AnyProblem(s, "byte " + std::to_string(rec.chunks[2].offset), "CRC32"));
  std::size_t read = 0;
  for (const ImportTopic& t : s.recording.topics) read += t.messages;
  EXPECT_EQ(read, total - rec.chunks[2].messages);
  EXPECT_LT(s.imu_rows, rec.imu);
  EXPECT_FALSE(s.recording.cut_at);
}

TEST(Import, NothingUsableIsAnInputErrorAndLeavesNoFolder) {
  io::testing::TempDir dir;
  {
    import::testing::McapTestWriter w(dir / "rec.mcap", {});
    const std::uint16_t ch = w.AddChannel("/scan", "sensor_msgs/msg/LaserScan");
    w.AddMessage(ch, 1, import::testing::CdrWriter().Finish());
    w.Finish();
  }
  try {
    RunImportJob(dir / "rec.mcap", dir / "flight", {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing usable"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "flight"));
  const RecordingListing l = ListRecording(dir / "rec.mcap", {});
  ASSERT_EQ(l.topics.size(), 1u);
  EXPECT_EQ(l.topics[0].messages, 1u);
  EXPECT_NE(l.topics[0].role.find("sensor_msgs/msg/LaserScan is not one flue reads"),
            std::string::npos);
}

TEST(Import, ChannelWithoutMessagesIsListedButNotChosen) {
  io::testing::TempDir dir;
  {
    import::testing::McapTestWriter w(dir / "rec.mcap", {});
    w.AddChannel("/a_silent/image", "sensor_msgs/msg/Image");
    const std::uint16_t cam[2] = {w.AddChannel("/left", "sensor_msgs/msg/Image"),
                                  w.AddChannel("/right", "sensor_msgs/msg/Image")};
    const cv::Mat pixels(4, 6, CV_8UC1, cv::Scalar(9));
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 2; ++c) {
        const std::int64_t t = 1'000'000'000 + i * 100'000'000ll + c;
        w.AddMessage(cam[c], t, import::testing::ImageMessage(t, pixels, "mono8"));
      }
    w.Finish();
  }
  const ImportJobSummary s = RunImportJob(dir / "rec.mcap", dir / "flight", {});
  EXPECT_EQ(s.recording.cam0, "/left");
  EXPECT_EQ(s.recording.cam1, "/right");
  EXPECT_EQ(s.stereo_pairs, 3u);
  EXPECT_EQ(Topic(s, "/a_silent/image").messages, 0u);
  const cv::Mat png =
      cv::imread(dir / "flight/mav0/cam1/data/1000000001.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_8UC1);
  EXPECT_EQ(png.at<std::uint8_t>(3, 5), 9);
}

TEST(Import, CancelledFromProgressLeavesNoFolder) {
  io::testing::TempDir dir;
  McapWriterOptions mcap;
  mcap.chunk_bytes = 8 << 10;
  import::testing::WriteFlightMcap(dir / "rec.mcap", mcap);
  ImportJobOptions options;
  int calls = 0;
  options.progress = [&](const Progress& p) {
    EXPECT_EQ(p.stage, "reading");
    return ++calls < 5;
  };
  EXPECT_THROW(RunImportJob(dir / "rec.mcap", dir / "flight", options), Cancelled);
  EXPECT_EQ(calls, 5);
  EXPECT_FALSE(fs::exists(dir / "flight"));
}

TEST(Import, NamedTopicsOverrideTheChoice) {
  io::testing::TempDir dir;
  import::testing::WriteFlightMcap(dir / "rec.mcap", {});
  ImportJobOptions options;
  options.cam0_topic = "/cam1/image_raw";
  options.cam1_topic = "/cam0/image_raw";
  options.poses_topic = "/vehicle/pose";
  const RecordingListing l = ListRecording(dir / "rec.mcap", options);
  EXPECT_EQ(l.cam0, "/cam1/image_raw");
  EXPECT_EQ(l.poses, "/vehicle/pose");
  options.imu_topic = "/odom";
  EXPECT_THROW(ListRecording(dir / "rec.mcap", options), InputError);
  options.imu_topic = "/nope";
  EXPECT_THROW(ListRecording(dir / "rec.mcap", options), InputError);
}

}  // namespace
}  // namespace flue::pipeline
