// flue import of ROS 1 bags (written by rosbag_storage's own writer) and of
// rosbag2 SQLite3 bags (written through SQLite to rosbag2's schema).

#include <sqlite3.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "io/dataset.h"
#include "io/error.h"
#include "io/flight_check.h"
#include "io/kalibr.h"
#include "io/pose_file.h"
#include "pipeline/import_job.h"
#include "tests/import/import_flight.h"
#include "tests/import/ros1_test_writer.h"
#include "tests/support/flight_fixture.h"

namespace flue::pipeline {
namespace {

namespace fs = std::filesystem;
using import::testing::Ros1Flight;
using import::testing::Ros1FlightOptions;

bool AnyProblem(const ImportJobSummary& s, const std::string& a, const std::string& b = "") {
  for (const io::Problem& p : s.recording.problems.items())
    if (p.ToString().find(a) != std::string::npos && p.ToString().find(b) != std::string::npos)
      return true;
  return false;
}

std::string AllProblems(const ImportJobSummary& s) {
  std::string all;
  for (const io::Problem& p : s.recording.problems.items()) all += p.ToString() + "\n";
  return all;
}

const ImportTopic& Topic(const RecordingListing& l, const std::string& name) {
  for (const ImportTopic& t : l.topics)
    if (t.topic == name) return t;
  throw std::runtime_error("no topic " + name);
}

// Frames, pixels, IMU rows and poses of the imported flight against what was written.
void ExpectFlight(const fs::path& dir, const Ros1Flight& rec) {
  io::DatasetOptions d;
  d.root = dir;
  const io::Dataset flight = io::LoadDataset(d);
  ASSERT_EQ(flight.cameras.size(), 2u);
  EXPECT_EQ(flight.trajectory.size(), rec.poses);
  import::testing::ExpectExactFrames(flight, rec.cam0_bgr, rec.cam0_ns, rec.cam1_bgr, rec.cam1_ns);
  io::FlightCheckOptions check;
  check.dataset = d;
  check.decode_images = true;
  const io::FlightReport report = io::CheckFlight(check);
  EXPECT_EQ(report.problems.CountErrors(), 0u) << report.problems.items()[0].ToString();
  const std::string imu = io::testing::ReadFile(dir / "mav0/imu0/data.csv");
  EXPECT_NE(imu.find("\n" + std::to_string(import::testing::kStartNs) + ",0,0.2,-0.3,0.1,9.81,0\n"),
            std::string::npos);
}

// The camchain made from CameraInfo and /tf_static is the one the flight was made with.
void ExpectCamchain(const fs::path& file, bool with_imu) {
  const std::vector<io::CameraCalibration> cams = io::ReadCamchain(file);
  ASSERT_EQ(cams.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    const io::Camera& cam = cams[c].camera;
    EXPECT_EQ(cam.width(), 64);
    EXPECT_EQ(cam.height(), 40);
    EXPECT_EQ(cam.intrinsics().fx, 50);
    EXPECT_EQ(cam.intrinsics().cy, 20);
    EXPECT_EQ(cam.model(), io::DistortionModel::kRadTan);
    EXPECT_EQ(cam.coeffs(), (std::vector<double>{0.01, -0.002, 0.0005, -0.0003}));
    EXPECT_EQ(cams[c].has_cam_from_body, with_imu);
    if (with_imu) {
      EXPECT_LT((cams[c].cam_from_body.translation() - Eigen::Vector3d(0, 0.1 * c, 0)).norm(),
                1e-12);
    }
  }
  ASSERT_TRUE(cams[1].cam_from_previous);
  EXPECT_LT((cams[1].cam_from_previous->translation() - Eigen::Vector3d(0, 0.1, 0)).norm(), 1e-12);
  EXPECT_LT((cams[1].cam_from_previous->linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

class Ros1Layout : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

TEST_P(Ros1Layout, ImportsExactPixelsImuPosesAndACamchainFromCameraInfo) {
  io::testing::TempDir dir;
  Ros1FlightOptions o;
  std::tie(o.compression, o.compressed_images) = GetParam();
  o.chunk_bytes = 16 << 10;
  const Ros1Flight rec = import::testing::WriteFlightBag(dir / "rec.bag", o);
  const ImportJobSummary s = RunImportJob(dir / "rec.bag", dir / "flight", {});
  EXPECT_EQ(s.recording.format, "ROS 1 bag 2.0");
  EXPECT_TRUE(s.recording.has_summary);  // the index's chunk infos
  EXPECT_FALSE(AnyProblem(s, "the index counts"));
  EXPECT_EQ(s.recording.problems.CountErrors(), 0u) << AllProblems(s);
  const std::string cam0 = o.compressed_images ? "/cam0/image_raw/compressed" : "/cam0/image_raw";
  EXPECT_EQ(s.recording.cam0, cam0);
  EXPECT_EQ(s.recording.camera_info0, "/cam0/camera_info");
  EXPECT_EQ(s.recording.camera_info1, "/cam1/camera_info");
  EXPECT_EQ(s.stereo_pairs, 12u);
  EXPECT_EQ(s.imu_rows, rec.imu);
  EXPECT_EQ(s.recording.poses, "/odom");
  EXPECT_EQ(Topic(s.recording, "/tf_static").role, "tf_static");
  EXPECT_EQ(Topic(s.recording, "/tf_static").imported, 2u);
  EXPECT_NE(Topic(s.recording, "/diagnostics").role.find("std_msgs/String is not one flue reads"),
            std::string::npos);
  EXPECT_NE(s.calibration.find("T_cn_cnm1 from /tf_static"), std::string::npos) << s.calibration;
  ExpectCamchain(dir / "flight/camchain.yaml", true);
  ExpectFlight(dir / "flight", rec);
  const io::Trajectory vehicle = io::ReadPoseFile(dir / "flight/trajectories/vehicle_pose.csv");
  ASSERT_EQ(vehicle.size(), rec.poses);
  EXPECT_NEAR(vehicle.poses()[5].world_from_body.translation().x(), std::cos(0.0), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Chunks, Ros1Layout,
                         ::testing::Values(std::make_tuple("none", false),
                                           std::make_tuple("bz2", false),
                                           std::make_tuple("lz4", false),
                                           std::make_tuple("lz4", true)));

// Zeroes the bag header's index_pos, as a recorder that lost power leaves it.
void DropIndex(const fs::path& bag) {
  std::string bytes = io::testing::ReadFile(bag);
  const std::size_t at = bytes.find("index_pos=");
  ASSERT_NE(at, std::string::npos);
  std::fill_n(bytes.begin() + static_cast<std::ptrdiff_t>(at + 10), 8, '\0');
  std::ofstream(bag, std::ios::binary) << bytes;
}

TEST(Ros1Import, BagWithoutItsIndexIsReadSequentiallyToTheSameFlight) {
  for (const std::string compression : {"none", "bz2", "lz4"}) {
    io::testing::TempDir dir;
    Ros1FlightOptions o;
    o.compression = compression;
    o.chunk_bytes = 16 << 10;
    const Ros1Flight rec = import::testing::WriteFlightBag(dir / "rec.bag", o);
    DropIndex(dir / "rec.bag");
    const ImportJobSummary s = RunImportJob(dir / "rec.bag", dir / "flight", {});
    EXPECT_TRUE(AnyProblem(s, "no index", "read record by record")) << AllProblems(s);
    EXPECT_EQ(s.recording.problems.CountErrors(), 0u) << AllProblems(s);
    EXPECT_EQ(s.stereo_pairs, 12u);
    EXPECT_EQ(s.imu_rows, rec.imu);
    ExpectCamchain(dir / "flight/camchain.yaml", true);
    ExpectFlight(dir / "flight", rec);
  }
}

TEST(Ros1Import, BagCutOffMidChunkKeepsEveryCompleteMessageAndSaysWhere) {
  io::testing::TempDir dir;
  Ros1FlightOptions o;
  o.compression = "lz4";
  o.chunk_bytes = 16 << 10;
  const Ros1Flight rec = import::testing::WriteFlightBag(dir / "rec.bag", o);
  const std::uintmax_t full = fs::file_size(dir / "rec.bag");
  DropIndex(dir / "rec.bag");  // the recorder never closed it
  fs::resize_file(dir / "rec.bag", full / 2);
  const ImportJobSummary s = RunImportJob(dir / "rec.bag", dir / "flight", {});
  ASSERT_TRUE(s.recording.cut_at);
  EXPECT_EQ(*s.recording.cut_at, full / 2);
  EXPECT_TRUE(AnyProblem(s, "ends at byte " + std::to_string(full / 2), "complete messages"))
      << AllProblems(s);
  EXPECT_GT(s.frames0, 2u);
  EXPECT_LT(s.frames0, 12u);
  EXPECT_GT(s.imu_rows, 0u);
  EXPECT_LT(s.imu_rows, rec.imu);
  io::DatasetOptions d;
  d.root = dir / "flight";
  EXPECT_EQ(io::LoadDataset(d).cameras[0].frames.size(), s.frames0);
}

// Compressed chunks decompress in blocks (bz2: 900 kB of input, rosbag's lz4:
// 1 MB): a cut one keeps the records of its complete blocks, which this small
// flight's single chunk has none of (the bench's 1920x1200 images do).
TEST(Ros1Import, CutInsideAnUncompressedChunkKeepsItsWholeRecords) {
  for (const std::string compression : {"none"}) {
  io::testing::TempDir dir;
  Ros1FlightOptions o;
  o.compression = compression;
  o.chunk_bytes = 1 << 30;  // one chunk: everything before the cut lies in it
  const Ros1Flight rec = import::testing::WriteFlightBag(dir / "rec.bag", o);
  const std::uintmax_t full = fs::file_size(dir / "rec.bag");
  DropIndex(dir / "rec.bag");
  fs::resize_file(dir / "rec.bag", full / 2);
  const ImportJobSummary s = RunImportJob(dir / "rec.bag", dir / "flight", {});
  EXPECT_TRUE(AnyProblem(s, "a chunk (" + compression + "; ", "wholly before the cut"))
      << AllProblems(s);
  // Half the file is about half of the frames (the images are most of the bytes;
  // random pixels do not compress).
  EXPECT_GE(s.frames0, 5u) << compression;
  EXPECT_LE(s.frames0, 7u) << compression;
  EXPECT_GT(s.imu_rows, rec.imu / 3) << compression;
  }
}

TEST(Ros1Import, BadImageAndBackwardsStampAreNamedByTopicAndIndexAndSkipped) {
  io::testing::TempDir dir;
  Ros1FlightOptions o;
  o.bad_step_at = 3;
  o.backwards_at = 5;
  const Ros1Flight rec = import::testing::WriteFlightBag(dir / "rec.bag", o);
  const ImportJobSummary s = RunImportJob(dir / "rec.bag", dir / "flight", {});
  EXPECT_EQ(s.frames0, 11u);
  EXPECT_EQ(s.frames1, 11u);
  EXPECT_TRUE(AnyProblem(s, "/cam0/image_raw message 3", "step 192 is less than 297 bytes"))
      << AllProblems(s);
  EXPECT_TRUE(AnyProblem(s, "/cam1/image_raw message 5", "timestamps going backwards"))
      << AllProblems(s);
  ExpectFlight(dir / "flight", rec);
}

TEST(Ros1Import, UnmappableDistortionWritesNoCamchainAndSaysWhy) {
  const std::pair<std::string, std::vector<double>> cases[] = {
      {"kannala_brandt", {0.1, 0.01, 0, 0}},
      {"plumb_bob", {0.01, -0.002, 0, 0, 0.03}},  // k3
  };
  for (const auto& [model, d] : cases) {
    io::testing::TempDir dir;
    Ros1FlightOptions o;
    o.distortion_model = model;
    o.distortion = d;
    import::testing::WriteFlightBag(dir / "rec.bag", o);
    const ImportJobSummary s = RunImportJob(dir / "rec.bag", dir / "flight", {});
    EXPECT_TRUE(s.calibration.empty());
    EXPECT_FALSE(fs::exists(dir / "flight/camchain.yaml"));
    EXPECT_TRUE(AnyProblem(s, "/cam0/camera_info message 0",
                           model == "plumb_bob" ? "beyond k2" : "unknown distortion model"))
        << AllProblems(s);
    EXPECT_TRUE(AnyProblem(s, "--calib camchain.yaml"));
    EXPECT_EQ(s.stereo_pairs, 12u);  // the rest is imported
  }
}

TEST(Ros1Import, WithoutTfStaticCam1ComesFromTheCameraInfosProjection) {
  io::testing::TempDir dir;
  Ros1FlightOptions o;
  o.tf_static = false;
  import::testing::WriteFlightBag(dir / "rec.bag", o);
  const ImportJobSummary s = RunImportJob(dir / "rec.bag", dir / "flight", {});
  EXPECT_NE(s.calibration.find("R and P"), std::string::npos) << s.calibration;
  EXPECT_TRUE(AnyProblem(s, "no T_cam_imu")) << AllProblems(s);
  ExpectCamchain(dir / "flight/camchain.yaml", false);
}

TEST(Ros1Import, TfChainBecomesThePoses) {
  io::testing::TempDir dir;
  Ros1FlightOptions o;
  o.tf_dynamic = true;
  o.odom_child = "base_link";
  const Ros1Flight rec = import::testing::WriteFlightBag(dir / "rec.bag", o);
  ImportJobOptions options;
  options.tf_world = "odom";
  options.tf_body = "imu";
  const ImportJobSummary s = RunImportJob(dir / "rec.bag", dir / "flight", options);
  EXPECT_EQ(s.tf_trajectory, "trajectories/tf_odom_imu.csv");
  EXPECT_EQ(s.poses, rec.poses);
  const io::Trajectory poses = io::ReadPoseFile(dir / "flight/poses.csv");
  ASSERT_EQ(poses.size(), rec.poses);
  // odom_from_imu = odom_from_base (yaw s at (cos s, sin s, 0.3 s)) * base_from_imu (0.05, 0, 0).
  const double step = 4 * 5;  // the 6th pose: step -20 + 5 * 4
  const double yaw = (-20 + step) * 0.005;
  const Eigen::Vector3d expected(std::cos(yaw) + 0.05 * std::cos(yaw),
                                 std::sin(yaw) + 0.05 * std::sin(yaw), 0.3 * yaw);
  EXPECT_LT((poses.poses()[5].world_from_body.translation() - expected).norm(), 1e-9);
  // /odom's poses are of base_link: moved onto the IMU by /tf_static, the same place.
  const io::Trajectory odom = io::ReadPoseFile(dir / "flight/trajectories/odom.csv");
  EXPECT_LT((odom.poses()[5].world_from_body.translation() - expected).norm(), 1e-9);
  EXPECT_TRUE(AnyProblem(s, "/odom", "moved onto the IMU's frame 'imu'")) << AllProblems(s);
  options.tf_body = "nowhere";
  const ImportJobSummary bad = RunImportJob(dir / "rec.bag", dir / "flight2", options);
  EXPECT_TRUE(AnyProblem(bad, "--tf-world odom --tf-body nowhere", "no transform names frame"))
      << AllProblems(bad);
}

TEST(Ros1Import, TheUpperCameraByTfStaticIsCam0) {
  io::testing::TempDir dir;
  Ros1FlightOptions o;
  o.cam1_height = 0.2;  // /cam1 sits above /cam0 in the IMU frame
  import::testing::WriteFlightBag(dir / "rec.bag", o);
  const RecordingListing l = ListRecording(dir / "rec.bag", {});
  EXPECT_EQ(l.cam0, "/cam1/image_raw");
  EXPECT_EQ(l.cam1, "/cam0/image_raw");
  const ImportJobSummary s = RunImportJob(dir / "rec.bag", dir / "flight", {});
  EXPECT_EQ(s.recording.cam0, "/cam1/image_raw");
  EXPECT_TRUE(AnyProblem(s, "the upper camera by /tf_static")) << AllProblems(s);
  EXPECT_EQ(s.recording.camera_info0, "/cam1/camera_info");
  ImportJobOptions named;  // named topics are taken as given
  named.cam0_topic = "/cam0/image_raw";
  named.cam1_topic = "/cam1/image_raw";
  EXPECT_EQ(ListRecording(dir / "rec.bag", named).cam0, "/cam0/image_raw");
}

TEST(Ros1Import, ListingNamesTheFormatTheIndexAndEveryRole) {
  io::testing::TempDir dir;
  import::testing::WriteFlightBag(dir / "rec.bag", {});
  const RecordingListing l = ListRecording(dir / "rec.bag", {});
  EXPECT_EQ(l.format, "ROS 1 bag 2.0");
  EXPECT_EQ(l.profile, "ros1");
  EXPECT_TRUE(l.has_summary);
  EXPECT_EQ(Topic(l, "/cam0/image_raw").role, "cam0");
  EXPECT_EQ(Topic(l, "/cam1/camera_info").role, "camera_info cam1");
  EXPECT_EQ(Topic(l, "/imu").role, "imu0");
  EXPECT_EQ(Topic(l, "/vehicle/pose").role, "trajectory");
  EXPECT_EQ(Topic(l, "/imu").encoding, "ros1");
  EXPECT_EQ(Topic(l, "/imu").messages, 261u);  // 5 ms steps from -100 ms to 1.2 s
}

// rosbag2's SQLite3 storage, written here through SQLite with the schema of
// rosbag2_storage_sqlite3 (schema version 3+: topics with offered_qos_profiles,
// messages with id, topic_id, timestamp, data).
class Db3Sink : public import::testing::MessageSink {
 public:
  explicit Db3Sink(const std::string& path) {
    sqlite3_open(path.c_str(), &db_);
    Exec(
        "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);"
        "INSERT INTO schema VALUES(4, 'humble');"
        "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,"
        "metadata TEXT NOT NULL);"
        "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
        "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);"
        "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,"
        "timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
        "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
        "BEGIN;");
  }
  ~Db3Sink() override {
    Exec("COMMIT;");
    sqlite3_close(db_);
  }
  std::uint16_t AddChannel(const std::string& topic, const std::string& type) override {
    const auto id = static_cast<std::uint16_t>(++topics_);
    Exec("INSERT INTO topics VALUES(" + std::to_string(id) + ", '" + topic + "', '" + type +
         "', 'cdr', '');");
    return id;
  }
  void AddMessage(std::uint16_t channel, std::uint64_t t,
                  const import::testing::Bytes& message) override {
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db_, "INSERT INTO messages(topic_id, timestamp, data) VALUES(?, ?, ?)", -1,
                       &stmt, nullptr);
    sqlite3_bind_int(stmt, 1, channel);
    sqlite3_bind_int64(stmt, 2, static_cast<sqlite3_int64>(t));
    sqlite3_bind_blob(stmt, 3, message.data(), static_cast<int>(message.size()), SQLITE_TRANSIENT);
    EXPECT_EQ(sqlite3_step(stmt), SQLITE_DONE);
    sqlite3_finalize(stmt);
  }

 private:
  void Exec(const std::string& sql) {
    char* error = nullptr;
    EXPECT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK)
        << (error ? error : "");
    sqlite3_free(error);
  }
  sqlite3* db_ = nullptr;
  int topics_ = 0;
};

TEST(Db3Import, Rosbag2SqliteBagAndItsFolderImportLikeTheMcap) {
  io::testing::TempDir dir;
  fs::create_directories(dir / "bag");
  import::testing::FlightRecording rec;
  {
    Db3Sink sink(dir / "bag/bag_0.db3");
    rec = import::testing::WriteFlight(sink);
  }
  std::ofstream(dir / "bag/metadata.yaml")
      << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
         "  relative_file_paths:\n    - bag_0.db3\n  compression_format: \"\"\n"
         "  compression_mode: \"\"\n";
  import::testing::WriteFlightCamchain(dir / "camchain.yaml");
  ImportJobOptions options;
  options.calibration_path = dir / "camchain.yaml";
  for (const fs::path& input : std::vector<fs::path>{dir / "bag/bag_0.db3", dir / "bag"}) {
    const fs::path out = dir / ("flight_" + input.filename().string());
    const ImportJobSummary s = RunImportJob(input, out, options);
    EXPECT_EQ(s.recording.problems.CountErrors(), 0u) << AllProblems(s);
    EXPECT_NE(s.recording.format.find("SQLite3"), std::string::npos) << s.recording.format;
    EXPECT_EQ(s.stereo_pairs, 12u);
    EXPECT_EQ(s.imu_rows, rec.imu);
    EXPECT_EQ(s.poses, rec.poses);
    io::DatasetOptions d;
    d.root = out;
    const io::Dataset flight = io::LoadDataset(d);
    for (std::size_t i = 0; i < 12; ++i) {
      const cv::Mat png = cv::imread(flight.cameras[1].frames.PathOf(i), cv::IMREAD_UNCHANGED);
      EXPECT_EQ(cv::norm(png, rec.cam1_bgr[i], cv::NORM_INF), 0) << i;
    }
  }
}

TEST(Db3Import, DamagedDatabaseKeepsTheRowsBeforeTheDamage) {
  io::testing::TempDir dir;
  {
    Db3Sink sink(dir / "bag_0.db3");
    import::testing::WriteFlight(sink);
  }
  const std::uintmax_t full = fs::file_size(dir / "bag_0.db3");
  fs::resize_file(dir / "bag_0.db3", full * 3 / 5);
  try {
    const ImportJobSummary s = RunImportJob(dir / "bag_0.db3", dir / "flight", {});
    EXPECT_TRUE(AnyProblem(s, "bag_0.db3")) << AllProblems(s);
    EXPECT_GT(s.recording.problems.CountErrors(), 0u);
  } catch (const InputError& e) {
    // SQLite may find the damage before the first row: then nothing is usable.
    EXPECT_NE(std::string(e.what()).find("bag_0.db3"), std::string::npos) << e.what();
    EXPECT_FALSE(fs::exists(dir / "flight"));
  }
}

}  // namespace
}  // namespace flue::pipeline
