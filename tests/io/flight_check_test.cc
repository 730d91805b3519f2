#include "io/flight_check.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "io/error.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

namespace fs = std::filesystem;
using testing::ReplaceInFile;
using testing::TempDir;
using testing::WriteFile;

// The tiny flight's first frame, and the data.csv line of frame i.
constexpr std::int64_t kFirstFrameNs = 1'700'000'000'000'000'000LL;
std::string FrameFile(int i) { return std::to_string(kFirstFrameNs + i * 100'000'000LL) + ".png"; }

class FlightCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::CopyTinyFlight(flight_);
    before_ = testing::Snapshot(flight_);
  }

  // Checks the flight and asserts that checking wrote nothing into it.
  FlightReport Check(bool decode = false) {
    FlightCheckOptions options;
    options.dataset.root = flight_.string();
    options.decode_images = decode;
    FlightReport report = CheckFlight(options);
    EXPECT_EQ(testing::Snapshot(flight_), before_) << "the check changed the flight folder";
    return report;
  }

  // Call after breaking the flight, before Check().
  void Rebase() { before_ = testing::Snapshot(flight_); }

  std::string Path(const std::string& relative) const { return (flight_ / relative).string(); }

  TempDir temp_;
  fs::path flight_ = temp_.path() / "flight";
  std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> before_;
};

std::string AllProblems(const FlightReport& report) {
  std::string text;
  for (const Problem& p : report.problems.items()) {
    text += (p.severity == Severity::kError ? "error: " : "warning: ") + p.ToString() + "\n";
  }
  return text;
}

// True when an error was reported at exactly `place` with `message` in its text.
bool HasError(const FlightReport& report, const std::string& place, const std::string& message) {
  for (const Problem& p : report.problems.items()) {
    if (p.severity == Severity::kError && p.place == place &&
        p.message.find(message) != std::string::npos) {
      return true;
    }
  }
  return false;
}

TEST_F(FlightCheck, CleanFlightPassesWithItsSummary) {
  const FlightReport r = Check(true);
  EXPECT_TRUE(r.Clean()) << AllProblems(r);
  ASSERT_EQ(r.cameras.size(), 2u);
  EXPECT_EQ(r.cameras[0].frames, 8u);
  EXPECT_NEAR(r.cameras[1].rate_hz, 10.0, 1e-9);
  EXPECT_NEAR(r.cameras[0].duration_s, 0.7, 1e-9);
  EXPECT_EQ(r.cameras[0].image_width, 96);
  EXPECT_EQ(r.stereo_pairs, 8u);
  EXPECT_NEAR(r.baseline_m, 0.2, 1e-12);
  EXPECT_EQ(r.frames_without_pose, 0u);
  EXPECT_EQ(r.calibration_file, "camchain.yaml");
  EXPECT_EQ(r.poses_file, "poses.csv");
}

TEST_F(FlightCheck, LoadDatasetGivesFramesPosesAndRig) {
  DatasetOptions options;
  options.root = flight_.string();
  const Dataset d = LoadDataset(options);
  ASSERT_TRUE(d.Rig());
  EXPECT_NEAR(d.Rig()->BaselineM(), 0.2, 1e-12);
  const PoseSample pose = d.BodyPoseAtFrame(0, 3);
  ASSERT_EQ(pose.status, PoseLookup::kOk);
  EXPECT_EQ(d.cameras[0].frames.Load(3).cols, 96);
}

TEST_F(FlightCheck, TruncatedCsvNamesTheLastLine) {
  const std::string csv = Path("mav0/cam1/data.csv");
  const std::string content = testing::ReadFile(csv);
  WriteFile(csv, content.substr(0, content.size() - 30));  // cuts into the last row's timestamp
  Rebase();
  const FlightReport r = Check();
  EXPECT_TRUE(HasError(r, "mav0/cam1/data.csv:9", "expected 2 fields")) << AllProblems(r);
}

TEST_F(FlightCheck, MalformedCsvRowsAreNamed) {
  ReplaceInFile(Path("mav0/cam0/data.csv"), std::to_string(kFirstFrameNs + 200'000'000LL) + ",",
                "17000000x0200000000,");
  ReplaceInFile(Path("mav0/cam0/data.csv"), "," + FrameFile(4), "," + FrameFile(4) + ",extra");
  Rebase();
  const FlightReport r = Check();
  EXPECT_TRUE(HasError(r, "mav0/cam0/data.csv:4",
                       "timestamp '17000000x0200000000' is not an integer number of nanoseconds"))
      << AllProblems(r);
  EXPECT_TRUE(
      HasError(r, "mav0/cam0/data.csv:6", "expected 2 fields (timestamp [ns], filename), found 3"));
}

TEST_F(FlightCheck, NonMonotonicTimestampsAreNamed) {
  // Row 5 gets the timestamp of row 3.
  ReplaceInFile(Path("mav0/cam0/data.csv"), std::to_string(kFirstFrameNs + 300'000'000LL) + ",",
                std::to_string(kFirstFrameNs + 100'000'000LL) + ",");
  Rebase();
  const FlightReport r = Check();
  EXPECT_TRUE(HasError(r, "mav0/cam0/data.csv:5",
                       "timestamp 1700000000100000000 is not after the previous row "
                       "(1700000000200000000)"))
      << AllProblems(r);
}

TEST_F(FlightCheck, MissingImageIsNamed) {
  fs::remove(Path("mav0/cam0/data/" + FrameFile(2)));
  Rebase();
  const FlightReport r = Check();
  EXPECT_TRUE(HasError(r, "mav0/cam0/data/" + FrameFile(2) + " (data.csv:4)", "missing"))
      << AllProblems(r);
  EXPECT_EQ(r.cameras[0].bad_images, 1u);
}

TEST_F(FlightCheck, TruncatedImageIsFoundFromItsHeader) {
  const std::string png = Path("mav0/cam1/data/" + FrameFile(5));
  WriteFile(png, testing::ReadFile(png).substr(0, 200));
  Rebase();
  const FlightReport r = Check();
  EXPECT_TRUE(HasError(r, "mav0/cam1/data/" + FrameFile(5) + " (data.csv:7)", "truncated PNG"))
      << AllProblems(r);
}

TEST_F(FlightCheck, CorruptImageDataIsFoundByDecoding) {
  const std::string png = Path("mav0/cam1/data/" + FrameFile(6));
  std::string bytes = testing::ReadFile(png);
  for (std::size_t i = 60; i < bytes.size() - 20; ++i) bytes[i] = static_cast<char>(i * 7);
  WriteFile(png, bytes);  // header and end intact, compressed data garbage
  Rebase();
  EXPECT_TRUE(Check(false).Clean());
  const FlightReport r = Check(true);
  EXPECT_TRUE(HasError(r, "mav0/cam1/data/" + FrameFile(6) + " (data.csv:8)", "cannot be decoded"))
      << AllProblems(r);
}

TEST_F(FlightCheck, NanAndNonUnitQuaternionsAreNamed) {
  const std::string poses = Path("poses.csv");
  std::string content = testing::ReadFile(poses);
  // Line 3: w := nan; line 5: all quaternion components doubled.
  std::vector<std::string> lines;
  for (std::size_t s = 0, e; s < content.size(); s = e + 1) {
    e = content.find('\n', s);
    lines.push_back(content.substr(s, e - s));
  }
  auto set_quaternion = [&](std::size_t line_number, const std::string& q) {
    std::string& line = lines[line_number - 1];
    std::size_t comma = 0;
    for (int i = 0; i < 4; ++i) comma = line.find(',', comma + 1);
    line = line.substr(0, comma + 1) + q;
  };
  set_quaternion(3, "nan,0,0,0");
  set_quaternion(5, "2,0,0,0.1");
  content.clear();
  for (const std::string& line : lines) content += line + "\n";
  WriteFile(poses, content);
  Rebase();
  const FlightReport r = Check();
  const std::string place = "poses.csv";
  EXPECT_TRUE(HasError(r, place + ":3", "quaternion is not finite")) << AllProblems(r);
  EXPECT_TRUE(HasError(r, place + ":5", "quaternion norm 2.0")) << AllProblems(r);
}

TEST_F(FlightCheck, YamlWrongTypeIsNamedWithLine) {
  ReplaceInFile(Path("camchain.yaml"), "resolution: [96, 60]", "resolution: [96, sixty]");
  Rebase();
  const FlightReport r = Check();
  EXPECT_TRUE(HasError(r, "camchain.yaml:11", "cam0.resolution: expected a number, found 'sixty'"))
      << AllProblems(r);
}

TEST_F(FlightCheck, YamlMissingKeysAreNamed) {
  ReplaceInFile(Path("camchain.yaml"), "  camera_model: pinhole\n", "");
  Rebase();
  const FlightReport r = Check();
  EXPECT_TRUE(HasError(r, "camchain.yaml:2", "cam0: missing key 'camera_model'")) << AllProblems(r);
}

TEST_F(FlightCheck, ResolutionDisagreeingWithImagesIsNamed) {
  ReplaceInFile(Path("camchain.yaml"), "resolution: [96, 60]", "resolution: [752, 480]");
  Rebase();
  const FlightReport r = Check();
  EXPECT_TRUE(HasError(r, "mav0/cam0/data/" + FrameFile(0) + " (data.csv:2)",
                       "image is 96x60 but the calibration of cam0 says 752x480"))
      << AllProblems(r);
}

TEST_F(FlightCheck, WithoutCamchainEurocSensorYamlIsUsed) {
  fs::remove(Path("camchain.yaml"));
  Rebase();
  const FlightReport r = Check();
  EXPECT_TRUE(r.Clean()) << AllProblems(r);
  EXPECT_EQ(r.calibration_file, "mav0/camN/sensor.yaml");
  EXPECT_NEAR(r.baseline_m, 0.2, 1e-12);
}

TEST_F(FlightCheck, DroppedFramesAndPoseGapsAreWarnings) {
  fs::remove(Path("mav0/cam0/data/" + FrameFile(4)));
  ReplaceInFile(Path("mav0/cam0/data.csv"),
                std::to_string(kFirstFrameNs + 400'000'000LL) + "," + FrameFile(4) + "\n", "");
  Rebase();
  const FlightReport r = Check();
  EXPECT_EQ(r.problems.CountErrors(), 0u) << AllProblems(r);
  EXPECT_EQ(r.cameras[0].dropped_frames, 1u);
  EXPECT_EQ(r.stereo_pairs, 7u);
  EXPECT_EQ(r.unpaired_frames, 1u);
}

TEST_F(FlightCheck, FramesOutsideThePosesAreCounted) {
  FlightCheckOptions options;
  options.dataset.root = flight_.string();
  const std::string poses = (temp_.path() / "short.tum").string();
  WriteFile(poses, "1700000000.25 0 0 0 0 0 0 1\n1700000000.45 0 0 0 0 0 0 1\n");
  options.dataset.poses_path = poses;
  const FlightReport r = CheckFlight(options);
  EXPECT_EQ(r.problems.CountErrors(), 0u) << AllProblems(r);
  // Frames at 0.0-0.2 s are before, 0.5-0.7 s after: 6 per camera.
  EXPECT_EQ(r.frames_without_pose, 12u);
}

TEST(FlightCheckEmpty, EmptyAndMissingFoldersAreNamed) {
  TempDir temp;
  FlightCheckOptions options;
  options.dataset.root = temp.path().string();
  FlightReport r = CheckFlight(options);
  EXPECT_TRUE(HasError(r, temp.path().string(), "has no mav0 folder")) << AllProblems(r);

  fs::create_directories(temp.path() / "mav0" / "cam0" / "data");
  fs::create_directories(temp.path() / "mav0" / "cam1");
  WriteFile(temp / "mav0/cam0/data.csv", "#timestamp [ns],filename\n");
  r = CheckFlight(options);
  EXPECT_TRUE(HasError(r, "mav0/cam0/sensor.yaml", "missing")) << AllProblems(r);

  options.dataset.root = (temp.path() / "nope").string();
  r = CheckFlight(options);
  EXPECT_TRUE(HasError(r, options.dataset.root, "is not a folder"));
}

TEST(FlightCheckEmpty, EmptyDataCsvIsNamed) {
  TempDir temp;
  testing::CopyTinyFlight(temp.path() / "f");
  WriteFile(temp / "f/mav0/cam1/data.csv", "#timestamp [ns],filename\n");
  FlightCheckOptions options;
  options.dataset.root = (temp.path() / "f").string();
  const FlightReport r = CheckFlight(options);
  EXPECT_TRUE(HasError(r, "mav0/cam1/data.csv", "lists no frames")) << AllProblems(r);
}

TEST(FlightCheckOptions, InvalidOptionsThrow) {
  FlightCheckOptions options;
  EXPECT_THROW(CheckFlight(options), InputError);
  options.dataset.root = "/tmp";
  options.dataset.stereo_tolerance = 0.9;
  EXPECT_THROW(CheckFlight(options), InputError);
}

TEST(FlightCheckOptions, ProgressCanCancel) {
  TempDir temp;
  testing::CopyTinyFlight(temp.path() / "f");
  FlightCheckOptions options;
  options.dataset.root = (temp.path() / "f").string();
  options.decode_images = true;
  options.progress = [](const Progress&) { return false; };
  EXPECT_THROW(CheckFlight(options), Cancelled);
}

}  // namespace
}  // namespace flue::io
