#include "io/kalibr.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "io/error.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

using testing::TempDir;
using testing::WriteFile;

// A camchain as Kalibr writes it (values from a EuRoC-like VI sensor).
constexpr const char* kCamchain = R"(cam0:
  T_cam_imu:
  - [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975]
  - [0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768]
  - [-0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  distortion_model: radtan
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
  timeshift_cam_imu: 0.0051
cam1:
  T_cam_imu:
  - [0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556]
  - [0.999598781151, 0.0130119051815, 0.0251588363115, 0.0453689425024]
  - [-0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038]
  - [0.0, 0.0, 0.0, 1.0]
  T_cn_cnm1:
  - [0.999997256477797, -0.002317135723275, -0.000343393120620, 0.110074137800478]
  - [0.002312067192432, 0.999898048507103, -0.014090668452683, -0.000156612054392]
  - [0.000376008102320, 0.014089835846691, 0.999900662638081, 0.000889382785432]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05]
  distortion_model: radtan
  intrinsics: [457.587, 456.134, 379.999, 255.238]
  resolution: [752, 480]
  rostopic: /cam1/image_raw
  timeshift_cam_imu: 0.0051
)";

std::vector<std::string> Messages(const Problems& problems) {
  std::vector<std::string> out;
  for (const Problem& p : problems.items()) out.push_back(p.ToString());
  return out;
}

TEST(Kalibr, ReadsACamchain) {
  TempDir dir;
  WriteFile(dir / "camchain.yaml", kCamchain);
  const auto cams = ReadCamchain(dir / "camchain.yaml");
  ASSERT_EQ(cams.size(), 2u);
  EXPECT_EQ(cams[1].name, "cam1");
  EXPECT_EQ(cams[0].camera.width(), 752);
  EXPECT_DOUBLE_EQ(cams[0].camera.intrinsics().cx, 367.215);
  EXPECT_DOUBLE_EQ(cams[0].timeshift_cam_imu_s, 0.0051);
  ASSERT_TRUE(cams[1].cam_from_previous);
  // T_cn_cnm1 is preferred over the two T_cam_imu.
  EXPECT_NEAR(Cam1FromCam0(cams)->translation().norm(), 0.11, 1e-3);
}

TEST(Kalibr, CamchainRoundTrip) {
  TempDir dir;
  WriteFile(dir / "camchain.yaml", kCamchain);
  auto cams = ReadCamchain(dir / "camchain.yaml");
  cams[1].camera = Camera(752, 480, {457.5, 456.1, 380, 255}, DistortionModel::kEquidistant,
                          {0.01, -0.002, 3e-4, -1e-5});
  WriteCamchain(dir / "out.yaml", cams);
  const auto back = ReadCamchain(dir / "out.yaml");
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].camera.model(), cams[i].camera.model());
    EXPECT_EQ(back[i].camera.coeffs(), cams[i].camera.coeffs());
    EXPECT_EQ(back[i].camera.intrinsics().fx, cams[i].camera.intrinsics().fx);
    EXPECT_TRUE(back[i].cam_from_body.isApprox(cams[i].cam_from_body, 1e-15));
    EXPECT_EQ(back[i].timeshift_cam_imu_s, cams[i].timeshift_cam_imu_s);
  }
  EXPECT_TRUE(back[1].cam_from_previous->isApprox(*cams[1].cam_from_previous, 1e-15));
}

// Kalibr's own tools read YAML 1.1 (PyYAML), where "1e-05" is a string: every
// number written must carry a '.' in its mantissa.
TEST(Kalibr, WrittenNumbersAreFloatsForYaml11Readers) {
  TempDir dir;
  WriteFile(dir / "camchain.yaml", kCamchain);
  auto cams = ReadCamchain(dir / "camchain.yaml");
  cams[0].timeshift_cam_imu_s = 0.0005;
  WriteCamchain(dir / "out.yaml", cams);
  const std::string text = testing::ReadFile(dir / "out.yaml");
  EXPECT_NE(text.find("1.76187114e-05"), std::string::npos);
  EXPECT_NE(text.find("timeshift_cam_imu: 5.0e-04"), std::string::npos) << text;
  EXPECT_EQ(ReadCamchain(dir / "out.yaml")[0].timeshift_cam_imu_s, 0.0005);
}

TEST(Kalibr, MissingKeyIsReportedWithLine) {
  TempDir dir;
  std::string broken = kCamchain;
  const std::string line = "  intrinsics: [458.654, 457.296, 367.215, 248.375]\n";
  broken.erase(broken.find(line), line.size());
  WriteFile(dir / "camchain.yaml", broken);
  const auto c = ReadCamchainTolerant(dir / "camchain.yaml", "camchain.yaml");
  ASSERT_EQ(c.problems.CountErrors(), 1u);
  EXPECT_EQ(Messages(c.problems)[0], "camchain.yaml:2: cam0: missing key 'intrinsics'");
}

TEST(Kalibr, WrongTypesAreReportedWithLine) {
  TempDir dir;
  std::string broken = kCamchain;
  broken.replace(broken.find("resolution: [752, 480]"), 22, "resolution: [752, wide]");
  broken.replace(broken.find("timeshift_cam_imu: 0.0051\ncam1"), 25, "timeshift_cam_imu: [0]");
  WriteFile(dir / "camchain.yaml", broken);
  const auto messages = Messages(ReadCamchainTolerant(dir / "camchain.yaml", "c.yaml").problems);
  ASSERT_EQ(messages.size(), 2u);
  EXPECT_EQ(messages[0], "c.yaml:12: cam0.resolution: expected a number, found 'wide'");
  EXPECT_EQ(messages[1], "c.yaml:14: cam0.timeshift_cam_imu: expected a number");
}

TEST(Kalibr, UnsupportedModelsAndBadMatricesAreNamed) {
  TempDir dir;
  std::string broken = kCamchain;
  broken.replace(broken.find("distortion_model: radtan"), 24, "distortion_model: fov");
  broken.replace(broken.find("[0.0, 0.0, 0.0, 1.0]"), 20, "[0.0, 0.0, 1.0, 1.0]");
  WriteFile(dir / "camchain.yaml", broken);
  const auto messages = Messages(ReadCamchainTolerant(dir / "camchain.yaml", "c.yaml").problems);
  ASSERT_EQ(messages.size(), 2u);
  EXPECT_NE(messages[0].find("cam0.distortion_model: 'fov' is not supported"), std::string::npos);
  EXPECT_NE(messages[1].find("c.yaml:3: cam0.T_cam_imu: last row must be [0, 0, 0, 1]"),
            std::string::npos);
}

TEST(Kalibr, SyntaxErrorNamesTheLine) {
  TempDir dir;
  WriteFile(dir / "camchain.yaml", "cam0:\n  intrinsics: [1, 2\n  resolution: 3\n");
  const auto c = ReadCamchainTolerant(dir / "camchain.yaml", "c.yaml");
  ASSERT_EQ(c.problems.CountErrors(), 1u);
  EXPECT_EQ(c.problems.items()[0].place.rfind("c.yaml:", 0), 0u);
  EXPECT_NE(c.problems.items()[0].message.find("YAML syntax"), std::string::npos);
  EXPECT_THROW(ReadCamchain(dir / "camchain.yaml"), InputError);
}

TEST(Kalibr, EmptyOrForeignYamlSaysWhatIsExpected) {
  TempDir dir;
  WriteFile(dir / "camchain.yaml", "imu0: {rate: 200}\n");
  const auto c = ReadCamchainTolerant(dir / "camchain.yaml", "c.yaml");
  ASSERT_EQ(c.problems.CountErrors(), 1u);
  EXPECT_EQ(c.problems.items()[0].ToString(),
            "c.yaml: no camera entries (expected keys cam0, cam1, ...)");
}

// EuRoC's sensor.yaml: T_BS is body_from_sensor, the inverse of Kalibr's T_cam_imu.
TEST(Kalibr, EurocSensorYamlRoundTripAndConvention) {
  TempDir dir;
  WriteFile(dir / "camchain.yaml", kCamchain);
  const auto cams = ReadCamchain(dir / "camchain.yaml");
  CameraCalibration cam0 = cams[0];
  cam0.rate_hz = 20;
  WriteEurocSensorYaml(dir / "sensor.yaml", cam0);
  const YAML::Node node = YAML::LoadFile(dir / "sensor.yaml");
  EXPECT_EQ(node["distortion_model"].as<std::string>(), "radial-tangential");
  EXPECT_NEAR(node["T_BS"]["data"][3].as<double>(), cam0.cam_from_body.inverse().translation().x(),
              1e-15);
  const auto back = ReadEurocSensorYamlTolerant(dir / "sensor.yaml", "sensor.yaml", "cam0");
  ASSERT_FALSE(back.problems.HasErrors()) << Messages(back.problems)[0];
  ASSERT_EQ(back.cameras.size(), 1u);
  EXPECT_TRUE(back.cameras[0].cam_from_body.isApprox(cam0.cam_from_body, 1e-15));
  EXPECT_EQ(back.cameras[0].rate_hz, 20);
}

TEST(Kalibr, OpenCvStyleYamlHeaderIsAccepted) {
  TempDir dir;
  WriteFile(
      dir / "sensor.yaml",
      "%YAML:1.0\n# General sensor definitions.\nsensor_type: camera\nT_BS:\n  cols: 4\n"
      "  rows: 4\n  data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\nrate_hz: 20\n"
      "resolution: [752, 480]\ncamera_model: pinhole\nintrinsics: [458.6, 457.3, 367.2, 248.4]\n"
      "distortion_model: radial-tangential\ndistortion_coefficients: [-0.28, 0.07, 0.0002, "
      "1.8e-05]\n");
  const auto c = ReadEurocSensorYamlTolerant(dir / "sensor.yaml", "sensor.yaml", "cam0");
  EXPECT_FALSE(c.problems.HasErrors());
  ASSERT_EQ(c.cameras.size(), 1u);
  EXPECT_EQ(c.cameras[0].camera.height(), 480);
}

}  // namespace
}  // namespace flue::io
