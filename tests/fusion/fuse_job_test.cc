// flue fuse as a job and as a command on a simulated flight written to disk: the
// files it writes, and the clear errors (file and row) for bad input.

#include "pipeline/fuse_job.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/imu.h"
#include "io/json_file.h"
#include "io/pose_file.h"
#include "tests/support/flight_fixture.h"
#include "tests/support/sensor_flight.h"

namespace flue::pipeline {
namespace {

namespace fs = std::filesystem;
using io::testing::TempDir;

// A 12-second flight: sources/, mav0/imu0/, ground_truth/trajectory.csv.
void WriteFlight(const fs::path& root) {
  io::testing::SensorFlightOptions o;
  o.speed_mps = 0.3;
  o.duration_s = 12;
  o.sources.laser.episode_gap_min_s = 3;  // an episode inside the short flight
  o.sources.laser.episode_gap_max_s = 4;
  const auto f = io::testing::SimulateSensorFlight(o);
  fs::create_directories(root / "sources");
  fs::create_directories(root / "mav0" / "imu0");
  fs::create_directories(root / "ground_truth");
  sim::WritePoseSources((root / "sources").string(), f.sources, o.sources);
  io::WriteImuCsv((root / "mav0/imu0/data.csv").string(), f.imu.samples);
  io::WriteImuSensorYaml((root / "mav0/imu0/sensor.yaml").string(), f.imu.calibration);
  io::WriteEurocPoses((root / "ground_truth/trajectory.csv").string(), f.truth);
}

FuseJobOptions Options(const fs::path& root, const fs::path& out) {
  FuseJobOptions o;
  for (const char* name : {"laser", "vo", "tags"})
    o.sources.push_back({name, (root / "sources" / (std::string(name) + ".csv")).string()});
  o.sources[1].relative = true;
  o.imu_dir = (root / "mav0/imu0").string();
  o.out_dir = out.string();
  o.truth_path = (root / "ground_truth/trajectory.csv").string();
  return o;
}

std::vector<std::string> Lines(const std::string& path) {
  std::istringstream in(io::testing::ReadFile(path));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

void WriteLines(const std::string& path, const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  io::testing::WriteFile(path, text);
}

// Runs the job expecting an InputError whose message holds each of `parts`.
void ExpectInputError(const FuseJobOptions& o, const std::vector<std::string>& parts) {
  try {
    RunFuse(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    for (const std::string& part : parts)
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

class FuseJob : public ::testing::Test {
 protected:
  void SetUp() override { WriteFlight(temp_.path() / "flight"); }
  fs::path root() const { return temp_.path() / "flight"; }
  fs::path out() const { return temp_.path() / "out"; }
  TempDir temp_;
};

TEST_F(FuseJob, WritesTrajectoryReportAndPlot) {
  const FuseJobSummary s = RunFuse(Options(root(), out()));
  for (const char* file : {"fused.csv", "fused.tum", "report.json", "plot.png",
                           "baselines/kalman.tum", "baselines/average.tum"}) {
    EXPECT_TRUE(fs::exists(out() / file)) << file;
  }
  const io::Trajectory fused = io::ReadPoseFile((out() / "fused.csv").string());
  EXPECT_EQ(fused.size(), s.result.fused.size());
  EXPECT_GT(fused.size(), 500u);  // 50 Hz over about 12 s
  const nlohmann::json report = io::ReadJsonFile((out() / "report.json").string());
  ASSERT_EQ(report["sources"].size(), 3u);
  EXPECT_EQ(report["sources"][0]["name"], "laser");
  EXPECT_GT(report["sources"][0]["rows"].get<int>(), 100);
  EXPECT_NEAR(report["sources"][0]["rate_hz"].get<double>(), 10, 0.1);
  EXPECT_GE(report["sources"][0]["outlier_episodes"].size(), 1u);
  EXPECT_TRUE(report["sources"][0]["outlier_episodes"][0].contains("start_s"));
  for (const char* method : {"fused", "kalman", "average", "laser", "vo", "tags"})
    EXPECT_TRUE(report["accuracy"].contains(method)) << method;
  EXPECT_LT(report["accuracy"]["fused"]["ate_rmse_m"].get<double>(),
            report["accuracy"]["tags"]["ate_rmse_m"].get<double>());
  EXPECT_LT(report["accuracy"]["fused"]["yaw_max_deg"].get<double>(), 1.0);
}

TEST_F(FuseJob, ExtrinsicTakesTheSensorToTheBody) {
  // The laser mounted 0.1 m forward and turned 90 deg about z: its rows as that sensor
  // reports them, and the extrinsic given back, fuse like the body's rows.
  Eigen::Isometry3d body_from_sensor = Eigen::Isometry3d::Identity();
  body_from_sensor.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  body_from_sensor.translation() = Eigen::Vector3d(0.1, 0, 0.05);
  const std::string laser = (root() / "sources/laser.csv").string();
  std::vector<io::StampedPose> rows = io::ReadPoseFile(laser).poses();
  for (io::StampedPose& p : rows) p.world_from_body = p.world_from_body * body_from_sensor;
  const std::string mounted = (root() / "sources/laser_sensor.csv").string();
  io::WriteEurocPoses(mounted, io::Trajectory(rows));
  const FuseJobSummary plain = RunFuse(Options(root(), out()));
  FuseJobOptions o = Options(root(), temp_.path() / "out2");
  o.sources[0].path = mounted;
  o.sources[0].body_from_sensor = body_from_sensor;
  const FuseJobSummary given = RunFuse(o);
  EXPECT_NEAR(given.accuracy[0].accuracy.ate_rmse_m, plain.accuracy[0].accuracy.ate_rmse_m, 1e-4);
  o.sources[0].body_from_sensor = Eigen::Isometry3d::Identity();  // forgotten: far worse
  const FuseJobSummary forgotten = RunFuse(o);
  EXPECT_GT(forgotten.accuracy[0].accuracy.ate_rmse_m, 2 * plain.accuracy[0].accuracy.ate_rmse_m);
}

TEST_F(FuseJob, NanRowNamesFileAndLine) {
  const std::string laser = (root() / "sources/laser.csv").string();
  std::vector<std::string> lines = Lines(laser);
  lines[5] = lines[5].substr(0, lines[5].find(',')) + ",nan,0,1,1,0,0,0";
  WriteLines(laser, lines);
  ExpectInputError(Options(root(), out()), {"laser.csv:6", "not finite"});
}

TEST_F(FuseJob, UnsortedRowsNameFileAndLine) {
  const std::string tags = (root() / "sources/tags.csv").string();
  std::vector<std::string> lines = Lines(tags);
  std::swap(lines[7], lines[8]);
  WriteLines(tags, lines);
  ExpectInputError(Options(root(), out()), {"tags.csv:9"});
}

TEST_F(FuseJob, ImuGapNamesFileAndLine) {
  const std::string imu = (root() / "mav0/imu0/data.csv").string();
  std::vector<std::string> lines = Lines(imu);
  lines.erase(lines.begin() + 1001, lines.begin() + 1021);  // 20 samples, 0.1 s
  WriteLines(imu, lines);
  ExpectInputError(Options(root(), out()), {"data.csv:1002", "gap"});
}

TEST_F(FuseJob, ImuNanAndMissingCalibrationAreErrors) {
  const std::string imu = (root() / "mav0/imu0/data.csv").string();
  std::vector<std::string> lines = Lines(imu);
  lines[20] = lines[20].substr(0, lines[20].find(',')) + ",nan,0,0,0,0,9.81";
  WriteLines(imu, lines);
  ExpectInputError(Options(root(), out()), {"data.csv:21"});
  fs::remove(root() / "mav0/imu0/sensor.yaml");
  ExpectInputError(Options(root(), out()), {"sensor.yaml"});
}

TEST_F(FuseJob, SourceOnAnotherClockIsNamed) {
  FuseJobOptions o = Options(root(), out());
  o.sources[2].time_offset_s = 3600;
  ExpectInputError(o, {"tags.csv", "never overlaps"});
  o.sources[2].time_offset_s = 0;
  o.sources[1].name = "laser";
  ExpectInputError(o, {"two sources are named laser"});
}

TEST_F(FuseJob, CommandExitCodes) {
  const std::string flue = FLUE_BINARY;
  const std::string r = root().string();
  const std::string sources = "laser=" + r + "/sources/laser.csv " + r + "/sources/vo.csv " + r +
                              "/sources/tags.csv --relative vo --imu " + r + "/mav0/imu0";
  io::testing::CommandResult ok =
      io::testing::RunShell(flue + " -q fuse " + sources + " --truth " + r +
                                "/ground_truth/trajectory.csv --out " + out().string(),
                            temp_);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("fused      ATE"), std::string::npos) << ok.out;
  EXPECT_TRUE(fs::exists(out() / "report.json"));
  const auto bad_sigma = io::testing::RunShell(
      flue + " -q fuse " + sources + " --sigma radar=0.1,1 --out " + out().string(), temp_);
  EXPECT_EQ(bad_sigma.exit_code, 2);
  EXPECT_NE(bad_sigma.err.find("no source is named 'radar'"), std::string::npos) << bad_sigma.err;
  const auto missing = io::testing::RunShell(
      flue + " -q fuse " + r + "/sources/none.csv --out " + out().string(), temp_);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.csv"), std::string::npos) << missing.err;
  const std::string laser = r + "/sources/laser.csv";
  std::vector<std::string> lines = Lines(laser);
  lines[3] = lines[3].substr(0, lines[3].find(',')) + ",0,nan,1,1,0,0,0";
  WriteLines(laser, lines);
  const auto nan =
      io::testing::RunShell(flue + " -q fuse " + sources + " --out " + out().string(), temp_);
  EXPECT_EQ(nan.exit_code, 2);
  EXPECT_NE(nan.err.find("laser.csv:4"), std::string::npos) << nan.err;
  const auto help = io::testing::RunShell(flue + " fuse --help", temp_);
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--time-offset"), std::string::npos);
  const auto bad_extrinsic = io::testing::RunShell(
      flue + " -q fuse " + sources + " --extrinsic laser=1,2,3 --out " + out().string(), temp_);
  EXPECT_EQ(bad_extrinsic.exit_code, 2);
  EXPECT_NE(bad_extrinsic.err.find("TX,TY,TZ,QW,QX,QY,QZ"), std::string::npos) << bad_extrinsic.err;
}

}  // namespace
}  // namespace flue::pipeline
