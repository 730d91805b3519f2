#include "io/imu.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "io/flight_check.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

namespace fs = std::filesystem;
using testing::ReplaceInFile;
using testing::TempDir;
using testing::WriteFile;

// The tiny flight's frames span [kFirstFrameNs, kFirstFrameNs + 0.7 s] at 10 Hz.
constexpr std::int64_t kFirstFrameNs = 1'700'000'000'000'000'000LL;
constexpr std::int64_t kImuPeriodNs = 5'000'000;  // 200 Hz

// A smooth 200 Hz stream from 0.1 s before the first frame to 0.1 s after the last.
std::vector<ImuSample> Stream(std::int64_t start_ns = kFirstFrameNs - 100'000'000LL,
                              int count = 181) {
  std::vector<ImuSample> samples(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double t = i * 0.005;
    samples[i].t_ns = start_ns + i * kImuPeriodNs;
    samples[i].gyro_rad_s = {0.1 * std::sin(3 * t), -0.2 * std::cos(2 * t), 0.05 + 0.01 * i};
    samples[i].accel_m_s2 = {0.3 * std::sin(5 * t), 0.1, 9.81 + 0.2 * std::cos(4 * t)};
  }
  return samples;
}

// EuRoC's own imu0/sensor.yaml (V1_01_easy), comments and all.
constexpr const char* kEurocSensorYaml = R"(#Default imu sensor yaml file
sensor_type: imu
comment: VI-Sensor IMU (ADIS16448)

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [1.0, 0.0, 0.0, 0.0,
         0.0, 1.0, 0.0, 0.0,
         0.0, 0.0, 1.0, 0.0,
         0.0, 0.0, 0.0, 1.0]
rate_hz: 200

# inertial sensor noise model parameters (static)
gyroscope_noise_density: 1.6968e-04     # [ rad / s / sqrt(Hz) ]   ( gyro "white noise" )
gyroscope_random_walk: 1.9393e-05       # [ rad / s^2 / sqrt(Hz) ] ( gyro bias diffusion )
accelerometer_noise_density: 2.0000e-3  # [ m / s^2 / sqrt(Hz) ]   ( accel "white noise" )
accelerometer_random_walk: 3.0000e-3    # [ m / s^3 / sqrt(Hz) ].  ( accel bias diffusion )
)";

bool HasProblem(const Problems& problems, Severity severity, const std::string& place,
                const std::string& message) {
  for (const Problem& p : problems.items()) {
    if (p.severity == severity && p.place == place && p.message.find(message) != std::string::npos)
      return true;
  }
  return false;
}

std::string All(const Problems& problems) {
  std::string text;
  for (const Problem& p : problems.items()) text += p.ToString() + "\n";
  return text;
}

TEST(ImuFile, CsvRoundTripIsExactAndKeepsLines) {
  TempDir temp;
  const std::vector<ImuSample> written = Stream();
  WriteImuCsv(temp / "data.csv", written);
  EXPECT_EQ(testing::ReadFile(temp / "data.csv").substr(0, 46),
            "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [");
  const ImuCsvContents read = ReadImuCsvTolerant(temp / "data.csv", "data.csv");
  EXPECT_TRUE(read.problems.items().empty()) << All(read.problems);
  ASSERT_EQ(read.samples.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) {
    EXPECT_EQ(read.samples[i].t_ns, written[i].t_ns);
    EXPECT_EQ(read.samples[i].gyro_rad_s, written[i].gyro_rad_s);
    EXPECT_EQ(read.samples[i].accel_m_s2, written[i].accel_m_s2);
    EXPECT_EQ(read.samples[i].line, static_cast<int>(i) + 2);  // after the header
  }
}

TEST(ImuFile, ReadsEurocSensorYaml) {
  TempDir temp;
  WriteFile(temp / "sensor.yaml", kEurocSensorYaml);
  const ImuCalibrationContents c = ReadImuSensorYamlTolerant(temp / "sensor.yaml", "sensor.yaml");
  EXPECT_TRUE(c.problems.items().empty()) << All(c.problems);
  EXPECT_TRUE(c.calibration.known);
  EXPECT_EQ(c.calibration.rate_hz, 200);
  EXPECT_EQ(c.calibration.noise.gyro_noise_density, 1.6968e-04);
  EXPECT_EQ(c.calibration.noise.gyro_random_walk, 1.9393e-05);
  EXPECT_EQ(c.calibration.noise.accel_noise_density, 2.0e-3);
  EXPECT_EQ(c.calibration.noise.accel_random_walk, 3.0e-3);
  EXPECT_TRUE(c.calibration.body_from_imu.isApprox(Eigen::Isometry3d::Identity()));
  // Our writer's file reads back the same.
  WriteImuSensorYaml(temp / "out.yaml", c.calibration);
  const ImuCalibrationContents again = ReadImuSensorYamlTolerant(temp / "out.yaml", "out.yaml");
  EXPECT_TRUE(again.calibration.known) << All(again.problems);
  EXPECT_EQ(again.calibration.noise.accel_random_walk, 3.0e-3);
  EXPECT_EQ(again.calibration.rate_hz, 200);
}

TEST(ImuFile, SensorYamlWithoutANoiseFieldNamesIt) {
  TempDir temp;
  std::string yaml = kEurocSensorYaml;
  yaml.replace(yaml.find("gyroscope_random_walk"), 21, "gyroscope_random_wolk");
  WriteFile(temp / "sensor.yaml", yaml);
  const ImuCalibrationContents c = ReadImuSensorYamlTolerant(temp / "sensor.yaml", "sensor.yaml");
  EXPECT_FALSE(c.calibration.known);
  ASSERT_TRUE(c.problems.HasErrors());
  EXPECT_NE(All(c.problems).find("missing key 'gyroscope_random_walk'"), std::string::npos)
      << All(c.problems);
  WriteFile(temp / "cam.yaml", "sensor_type: camera\n");
  EXPECT_NE(All(ReadImuSensorYamlTolerant(temp / "cam.yaml", "cam.yaml").problems)
                .find("sensor_type is 'camera', expected 'imu'"),
            std::string::npos);
}

TEST(ImuFile, BadRowsAreNamedAndSkipped) {
  TempDir temp;
  WriteFile(temp / "data.csv",
            "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
            "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n"
            "1000,0,0,0,0,0,9.8\n"
            "2000,0,nan,0,0,0,9.8\n"
            "3000,0,0,0,0,inf,9.8\n"
            "2500,0,0,0,0,0,9.8\n"
            "4000,0,0,0,0,9.8\n"
            "5000,0,0,x,0,0,9.8\n"
            "6000,0,0,0,0,0,9.8\n");
  const ImuCsvContents c = ReadImuCsvTolerant(temp / "data.csv", "imu0/data.csv");
  const Severity e = Severity::kError;
  EXPECT_TRUE(HasProblem(c.problems, e, "imu0/data.csv:3", "w_RS_S_y is nan")) << All(c.problems);
  EXPECT_TRUE(HasProblem(c.problems, e, "imu0/data.csv:4", "a_RS_S_y is inf"));
  EXPECT_TRUE(HasProblem(c.problems, e, "imu0/data.csv:5",
                         "timestamp 2500 is not after the previous row (3000)"));
  EXPECT_TRUE(HasProblem(c.problems, e, "imu0/data.csv:6", "expected 7 fields"));
  EXPECT_TRUE(HasProblem(c.problems, e, "imu0/data.csv:7", "w_RS_S_z 'x' is not a number"));
  EXPECT_EQ(c.rejected_rows, 5u);
  ASSERT_EQ(c.samples.size(), 2u);
  EXPECT_EQ(c.samples[1].t_ns, 6000);
  EXPECT_EQ(c.samples[1].line, 8);
}

class ImuCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::CopyTinyFlight(flight_);
    WriteImuSensorYaml(Path("mav0/imu0/sensor.yaml"), Adis16448());
  }
  static ImuCalibration Adis16448() {
    ImuCalibration c;
    c.rate_hz = 200;
    c.noise = {1.6968e-04, 1.9393e-05, 2.0e-3, 3.0e-3};
    return c;
  }
  void Write(const std::vector<ImuSample>& samples) {
    WriteImuCsv(Path("mav0/imu0/data.csv"), samples);
  }
  FlightReport Check() {
    FlightCheckOptions options;
    options.dataset.root = flight_.string();
    options.check_images = false;
    return CheckFlight(options);
  }
  std::string Path(const std::string& relative) const {
    fs::create_directories((flight_ / relative).parent_path());
    return (flight_ / relative).string();
  }
  TempDir temp_;
  fs::path flight_ = temp_.path() / "flight";
};

TEST_F(ImuCheck, CleanStreamIsSummarised) {
  Write(Stream());
  const FlightReport r = Check();
  EXPECT_TRUE(r.Clean()) << All(r.problems);
  ASSERT_TRUE(r.imu.present);
  EXPECT_EQ(r.imu.samples, 181u);
  EXPECT_NEAR(r.imu.rate_hz, 200, 1e-9);
  EXPECT_NEAR(r.imu.duration_s, 0.9, 1e-9);
  EXPECT_EQ(r.imu.gaps, 0u);
  EXPECT_EQ(r.imu.frames_outside, 0u);
  EXPECT_TRUE(r.imu.noise_known);
  const nlohmann::json j = ToJson(r);
  EXPECT_EQ(j["imu"]["samples"], 181);
  EXPECT_EQ(j["imu"]["rate_hz"], 200.0);
  EXPECT_EQ(j["imu"]["noise"]["gyroscope_noise_density"], 1.6968e-04);
  DatasetOptions d;
  d.root = flight_.string();
  const Dataset dataset = LoadDataset(d);
  ASSERT_TRUE(dataset.imu);
  EXPECT_EQ(dataset.imu->samples.size(), 181u);
  EXPECT_EQ(dataset.imu->calibration.noise.accel_random_walk, 3.0e-3);
}

TEST_F(ImuCheck, FlightWithoutImuSaysSo) {
  fs::remove_all(flight_ / "mav0/imu0");
  const FlightReport r = Check();
  EXPECT_FALSE(r.imu.present);
  EXPECT_TRUE(ToJson(r)["imu"].is_null());
  Path("mav0/imu0/sensor.yaml");  // an imu0 folder without data.csv
  EXPECT_TRUE(HasProblem(Check().problems, Severity::kError, "mav0/imu0/data.csv", "missing"));
}

TEST_F(ImuCheck, GapsAreNamedByRow) {
  std::vector<ImuSample> s = Stream();
  s.erase(s.begin() + 50, s.begin() + 52);    // 15 ms: two samples dropped, a warning
  s.erase(s.begin() + 100, s.begin() + 120);  // 105 ms: an error
  Write(s);
  const FlightReport r = Check();
  // Row = index + 2 (header, 1-based).
  EXPECT_TRUE(HasProblem(r.problems, Severity::kWarning, "mav0/imu0/data.csv:52",
                         "gap of 15 ms before this row (2 sample(s) missing)"))
      << All(r.problems);
  EXPECT_TRUE(
      HasProblem(r.problems, Severity::kError, "mav0/imu0/data.csv:102",
                 "gap of 105 ms before this row (20 sample(s) missing), longer than 50 ms"));
  EXPECT_EQ(r.imu.gaps, 2u);
  EXPECT_EQ(r.imu.dropped_samples, 22u);
  EXPECT_NEAR(r.imu.max_gap_ms, 105, 1e-9);
}

TEST_F(ImuCheck, SaturationIsNamedAtItsFirstRow) {
  std::vector<ImuSample> s = Stream();
  for (int i = 60; i < 66; ++i) s[i].gyro_rad_s.z() = 8.7266;  // +-500 deg/s, clipped
  for (int i = 90; i < 92; ++i) s[i].accel_m_s2.x() = -20;     // two rows: motion, not clipping
  Write(s);
  const FlightReport r = Check();
  EXPECT_TRUE(HasProblem(r.problems, Severity::kError, "mav0/imu0/data.csv:62",
                         "w_RS_S_z stays at 8.7266 for 6 rows, the stream's extreme"))
      << All(r.problems);
  EXPECT_EQ(r.imu.saturated_samples, 6u);
  EXPECT_EQ(r.problems.CountErrors(), 1u) << All(r.problems);
}

TEST_F(ImuCheck, NanAndUnsortedRowsFailTheCheck) {
  Write(Stream());
  const std::string csv = Path("mav0/imu0/data.csv");
  ReplaceInFile(csv, std::to_string(kFirstFrameNs) + ",", std::to_string(kFirstFrameNs) + ",nan,");
  ReplaceInFile(csv, std::to_string(kFirstFrameNs + 50 * kImuPeriodNs) + ",",
                std::to_string(kFirstFrameNs + 10 * kImuPeriodNs) + ",");
  const FlightReport r = Check();
  EXPECT_TRUE(
      HasProblem(r.problems, Severity::kError, "mav0/imu0/data.csv:22", "expected 7 fields"))
      << All(r.problems);
  EXPECT_TRUE(HasProblem(r.problems, Severity::kError, "mav0/imu0/data.csv:72",
                         "is not after the previous row"));
  EXPECT_EQ(r.imu.rejected_rows, 2u);
  EXPECT_EQ(ToJson(r)["imu"]["rejected_rows"], 2);
}

TEST_F(ImuCheck, TimeOverlapWithTheImages) {
  Write(Stream(kFirstFrameNs + 250'000'000LL, 100));  // frames 0-2 precede it
  FlightReport r = Check();
  EXPECT_TRUE(HasProblem(r.problems, Severity::kWarning, "mav0/cam0/data.csv:2",
                         "3 of 8 frames of cam0 lie outside the IMU's time"))
      << All(r.problems);
  EXPECT_EQ(r.imu.frames_outside, 6u);  // both cameras
  Write(Stream(kFirstFrameNs + 5'000'000'000LL));
  r = Check();
  EXPECT_TRUE(HasProblem(r.problems, Severity::kError, "mav0/cam1/data.csv:2",
                         "no frame of cam1 lies in the IMU's time"))
      << All(r.problems);
}

TEST_F(ImuCheck, CamchainTimeshiftMovesTheFramesIntoImuTime) {
  Write(Stream());
  // Kalibr's t_imu = t_cam + timeshift_cam_imu: 5 s puts cam1 after the IMU stream.
  const std::string camchain = testing::ReadFile(Path("camchain.yaml"));
  const std::size_t cam1 = camchain.rfind("timeshift_cam_imu: 0");
  ASSERT_NE(cam1, camchain.find("timeshift_cam_imu: 0"));  // cam1's, not cam0's
  WriteFile(Path("camchain.yaml"),
            camchain.substr(0, cam1) + "timeshift_cam_imu: 5" + camchain.substr(cam1 + 20));
  const FlightReport r = Check();
  EXPECT_TRUE(HasProblem(r.problems, Severity::kError, "mav0/cam1/data.csv:2",
                         "no frame of cam1 lies in the IMU's time"))
      << All(r.problems);
  EXPECT_FALSE(HasProblem(r.problems, Severity::kError, "mav0/cam0/data.csv:2", "no frame"));
  EXPECT_EQ(r.imu.frames_outside, 8u);
  DatasetOptions d;
  d.root = flight_.string();
  EXPECT_EQ(ReadDatasetTolerant(d).cameras[1].calibration.timeshift_cam_imu_s, 5.0);
}

TEST_F(ImuCheck, RateDifferentFromSensorYamlIsAWarning) {
  ImuCalibration c = Adis16448();
  c.rate_hz = 100;
  WriteImuSensorYaml(Path("mav0/imu0/sensor.yaml"), c);
  Write(Stream());
  const FlightReport r = Check();
  EXPECT_TRUE(HasProblem(r.problems, Severity::kWarning, "mav0/imu0/sensor.yaml",
                         "rate_hz is 100 but samples come at 200 Hz"))
      << All(r.problems);
}

}  // namespace
}  // namespace flue::io
