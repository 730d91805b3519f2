// EuRoC's mav0/state_groundtruth_estimate0/data.csv is ground truth: the flight
// loader exposes it as such and never takes it as the poses (the prior) unasked.

#include <filesystem>

#include <gtest/gtest.h>

#include "io/dataset.h"
#include "io/flight_check.h"
#include "io/pose_file.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTruth = "mav0/state_groundtruth_estimate0/data.csv";

class DatasetGroundTruth : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::CopyTinyFlight(flight_);
    // The simulator's true trajectory, where EuRoC keeps its Vicon/Leica truth.
    fs::create_directories((flight_ / kTruth).parent_path());
    fs::copy_file(flight_ / "ground_truth/trajectory.csv", flight_ / kTruth);
  }
  Dataset Load(const std::string& poses_path = "") const {
    DatasetOptions options;
    options.root = flight_.string();
    options.poses_path = poses_path;
    return ReadDatasetTolerant(options);
  }
  testing::TempDir temp_;
  fs::path flight_ = temp_.path() / "flight";
};

// The simulator's onboard estimate is not the truth: their first positions differ.
double FirstPositionDifference(const Trajectory& a, const Trajectory& b) {
  return (a.poses().front().world_from_body.translation() -
          b.poses().front().world_from_body.translation())
      .norm();
}

TEST_F(DatasetGroundTruth, PoseFileIsThePriorAndTheEurocFileIsTruth) {
  const Dataset d = Load();
  EXPECT_EQ(d.poses_file, "poses.csv");
  EXPECT_EQ(d.ground_truth_file, kTruth);
  ASSERT_FALSE(d.ground_truth.empty());
  const Trajectory onboard = ReadPoseFile((flight_ / "poses.csv").string());
  const Trajectory truth = ReadPoseFile((flight_ / "ground_truth/trajectory.csv").string());
  EXPECT_EQ(FirstPositionDifference(d.trajectory, onboard), 0.0);
  EXPECT_EQ(FirstPositionDifference(d.ground_truth, truth), 0.0);
  EXPECT_GT(FirstPositionDifference(onboard, truth), 1e-4);
}

TEST_F(DatasetGroundTruth, WithoutAPoseFileTheTruthIsNotTakenAsPoses) {
  fs::remove(flight_ / "poses.csv");
  fs::remove(flight_ / "poses.tum");
  const Dataset d = Load();
  EXPECT_TRUE(d.poses_file.empty());
  EXPECT_TRUE(d.trajectory.empty());
  EXPECT_EQ(d.ground_truth_file, kTruth);
  bool said = false;
  for (const Problem& p : d.problems.items()) {
    said |= p.severity == Severity::kWarning &&
            p.message.find(std::string(kTruth) +
                           " is the flight's ground truth, not used as its "
                           "poses") != std::string::npos;
  }
  EXPECT_TRUE(said);
  // flue check says which file is which, also in --json.
  FlightCheckOptions options;
  options.dataset.root = flight_.string();
  options.check_images = false;
  const nlohmann::json j = ToJson(CheckFlight(options));
  EXPECT_EQ(j["poses_file"], "");
  EXPECT_EQ(j["ground_truth"]["file"], kTruth);
  EXPECT_EQ(j["ground_truth"]["count"], d.ground_truth.size());
}

TEST_F(DatasetGroundTruth, NamedExplicitlyItMayBeThePoses) {
  const Dataset d = Load((flight_ / kTruth).string());
  EXPECT_EQ(d.poses_file, kTruth);
  EXPECT_EQ(d.ground_truth_file, kTruth);
  EXPECT_EQ(FirstPositionDifference(d.trajectory, d.ground_truth), 0.0);
}

TEST_F(DatasetGroundTruth, ABrokenTruthFileIsNamedByRow) {
  const std::string path = (flight_ / kTruth).string();
  const std::string content = testing::ReadFile(path);
  const std::size_t comma = content.find(',', content.find('\n'));
  testing::WriteFile(path, content.substr(0, comma) + "x" + content.substr(comma));  // row 2's time
  const Dataset d = Load();
  bool named = false;
  for (const Problem& p : d.problems.items())
    named |= p.severity == Severity::kError && p.place == std::string(kTruth) + ":2";
  EXPECT_TRUE(named);
}

TEST_F(DatasetGroundTruth, FlightWithoutTruthSaysNone) {
  fs::remove(flight_ / kTruth);
  const Dataset d = Load();
  EXPECT_TRUE(d.ground_truth_file.empty());
  EXPECT_TRUE(d.ground_truth.empty());
  FlightCheckOptions options;
  options.dataset.root = flight_.string();
  options.check_images = false;
  EXPECT_TRUE(ToJson(CheckFlight(options))["ground_truth"].is_null());
}

}  // namespace
}  // namespace flue::io
