#include "tests/import/writers/independent_import.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/calibration.h"
#include "io/kalibr.h"
#include "io/mesh.h"
#include "io/mesh_file.h"

namespace flue::import::testing {

namespace fs = std::filesystem;
using io::testing::RunShell;
using io::testing::TempDir;

namespace {

std::string Writers() { return FLUE_WRITERS_DIR; }
std::string Flue(const std::string& args) { return std::string(FLUE_BINARY) + " -q " + args; }

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

cv::Mat Luma(const cv::Mat& bgr) {
  cv::Mat grey(bgr.size(), CV_8UC1);
  for (int r = 0; r < bgr.rows; ++r)
    for (int c = 0; c < bgr.cols; ++c) {
      const cv::Vec3b& p = bgr.at<cv::Vec3b>(r, c);
      grey.at<std::uint8_t>(r, c) =
          static_cast<std::uint8_t>((77 * p[2] + 150 * p[1] + 29 * p[0] + 128) >> 8);
    }
  return grey;
}

// Pixels where `a` and `b` differ (same size and type asserted by the caller).
int Differing(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  return cv::countNonZero(diff.reshape(1));
}

// RGGB sites: (even, even) R, (odd, odd) B, else G; BGR channel indices.
// OpenCV's bilinear demosaicing extrapolates the outermost rows and columns,
// measured samples included, so they are left out.
int BayerSitesDiffering(const cv::Mat& source, const cv::Mat& debayered) {
  int bad = 0;
  for (int r = 1; r + 1 < source.rows; ++r)
    for (int c = 1; c + 1 < source.cols; ++c) {
      const int channel = (r % 2 == 0 && c % 2 == 0) ? 2 : (r % 2 == 1 && c % 2 == 1) ? 0 : 1;
      bad += source.at<cv::Vec3b>(r, c)[channel] != debayered.at<cv::Vec3b>(r, c)[channel];
    }
  return bad;
}

void ExpectImageFaithful(const cv::Mat& source, const cv::Mat& got, Pixels pixels,
                         const std::string& what) {
  ASSERT_FALSE(got.empty()) << what << ": not a readable PNG";
  ASSERT_EQ(got.size(), source.size()) << what;
  switch (pixels) {
    case Pixels::kExact:
      ASSERT_EQ(got.type(), CV_8UC3) << what;
      EXPECT_EQ(Differing(got, source), 0) << what << ": pixels differ from the source";
      break;
    case Pixels::kLuma:
      ASSERT_EQ(got.type(), CV_8UC1) << what;
      EXPECT_EQ(Differing(got, Luma(source)), 0) << what << ": not the source's luma";
      break;
    case Pixels::kLuma16: {
      ASSERT_EQ(got.type(), CV_16UC1) << what;
      cv::Mat expected;
      Luma(source).convertTo(expected, CV_16UC1, 257);
      EXPECT_EQ(Differing(got, expected), 0) << what << ": not the source's luma * 257";
      break;
    }
    case Pixels::kBayerRggb:
      ASSERT_EQ(got.type(), CV_8UC3) << what;
      EXPECT_EQ(BayerSitesDiffering(source, got), 0)
          << what << ": a measured RGGB sample changed (pattern read wrongly?)";
      break;
    case Pixels::kLossy:
      ASSERT_EQ(got.type(), CV_8UC3) << what;
      EXPECT_GE(cv::PSNR(got, source), 30.0) << what;
      break;
  }
}

}  // namespace

std::string SimulateFlight(const TempDir& temp) {
  std::string flight = temp / "flight";
  const auto r = RunShell(Flue("simulate --preset mockup --frames 20 --size 320x200 --seed 1 "
                               "--mesh-spacing 0 --out " +
                               flight),
                          temp);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  return flight;
}

std::string OdomSource(const std::string& flight) {
  return flight + "/ground_truth/trajectory.csv";
}

std::string NodeWritersMissing() {
  if (std::system("command -v node >/dev/null 2>&1") != 0) return "node is not installed";
  if (!fs::exists(Writers() + "/node_modules/@mcap/core") ||
      !fs::exists(Writers() + "/node_modules/@foxglove/rosmsg2-serialization"))
    return "the npm packages of tests/import/writers are not installed (scripts/setup.sh "
           "installs them; npm may have failed)";
  return "";
}

std::string RosbagWriterMissing() {
  if (std::system("/usr/bin/python3 -c 'import rosbag, sensor_msgs.msg, nav_msgs.msg, "
                  "tf2_msgs.msg, PIL' >/dev/null 2>&1") != 0)
    return "Debian's python3-rosbag, python3-sensor-msgs, python3-nav-msgs, python3-tf2-msgs "
           "or python3-pil is missing (scripts/setup.sh installs them)";
  return "";
}

std::string WriteMcapCommand(const std::string& flight, const std::string& out,
                             const std::string& options) {
  return "node " + Writers() + "/write_mcap.mjs " + flight + " " + out + " --odom " +
         OdomSource(flight) + " " + options;
}

std::string WriteRos1BagCommand(const std::string& flight, const std::string& out,
                                const std::string& options) {
  return "/usr/bin/python3 " + Writers() + "/write_ros1_bag.py " + flight + " " + out + " --odom " +
         OdomSource(flight) + " " + options;
}

std::string WriteDb3Command(const std::string& flight, const std::string& out,
                            const std::string& options) {
  return "/usr/bin/python3 " + Writers() + "/write_db3.py " + flight + " " + out + " --odom " +
         OdomSource(flight) + " " + options;
}

std::optional<std::string> FormatNotSupported(const std::string& recording, const TempDir& temp) {
  const auto r = RunShell(Flue("import " + recording + " --list"), temp);
  if (r.exit_code == 0) return std::nullopt;
  // What flue says today for a ROS 1 bag (read as MCAP) and for a rosbag2
  // folder (a file expected), or a plain "not supported".
  for (const char* reason :
       {"not an MCAP file", "is actually a directory", "not supported", "unsupported"})
    if (r.err.find(reason) != std::string::npos) return r.err;
  return std::nullopt;  // some other failure: the test runs and reports it
}

nlohmann::json Import(const std::string& recording, const std::string& out,
                      const std::string& flight, const TempDir& temp, bool calib) {
  const std::string calib_option = calib ? " --calib " + flight + "/camchain.yaml" : "";
  const auto r = RunShell(
      Flue("import " + recording + " --out " + out + calib_option + " --poses /laser/pose --json"),
      temp);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  if (r.exit_code != 0) return nlohmann::json();
  return nlohmann::json::parse(r.out);
}

std::string CameraInfoNotRead(const std::string& recording, const TempDir& temp) {
  const auto r = RunShell(Flue("import " + recording + " --list --json"), temp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return "the listing failed";
  const nlohmann::json listing = nlohmann::json::parse(r.out);
  for (const nlohmann::json& t : listing["topics"])
    if (t["topic"] == "/cam0/camera_info") {
      const std::string role = t["role"];
      return role.rfind("not imported", 0) == 0 ? role : "";
    }
  return "no /cam0/camera_info listed";
}

void UseEquidistantLenses(const std::string& flight) {
  std::vector<io::CameraCalibration> cameras = io::ReadCamchain(flight + "/camchain.yaml");
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const io::Camera& c = cameras[i].camera;
    const double k = 0.01 * static_cast<double>(i + 1);
    cameras[i].camera = io::Camera(c.width(), c.height(), c.intrinsics(),
                                   io::DistortionModel::kEquidistant, {k, -0.002, 3e-4, -1e-5});
  }
  io::WriteCamchain(flight + "/camchain.yaml", cameras);
}

void ExpectSameCalibration(const std::string& expected, const std::string& got) {
  const std::vector<io::CameraCalibration> a = io::ReadCamchain(expected);
  const std::vector<io::CameraCalibration> b = io::ReadCamchain(got);
  ASSERT_EQ(b.size(), a.size()) << got;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const io::Camera &ca = a[i].camera, &cb = b[i].camera;
    const std::string what = got + " " + b[i].name;
    EXPECT_EQ(b[i].name, a[i].name) << what;
    EXPECT_EQ(cb.width(), ca.width()) << what;
    EXPECT_EQ(cb.height(), ca.height()) << what;
    EXPECT_EQ(io::KalibrName(cb.model()), io::KalibrName(ca.model())) << what;
    EXPECT_TRUE(cb.K().isApprox(ca.K(), 1e-12)) << what << "\n" << cb.K() << "\n" << ca.K();
    ASSERT_EQ(cb.coeffs().size(), ca.coeffs().size()) << what;
    for (std::size_t k = 0; k < ca.coeffs().size(); ++k)
      EXPECT_NEAR(cb.coeffs()[k], ca.coeffs()[k], 1e-15) << what << " coefficient " << k;
    EXPECT_TRUE(b[i].has_cam_from_body) << what;
    EXPECT_LT((b[i].cam_from_body.matrix() - a[i].cam_from_body.matrix()).norm(), 1e-9)
        << what << " T_cam_imu\n"
        << b[i].cam_from_body.matrix();
    ASSERT_EQ(b[i].cam_from_previous.has_value(), a[i].cam_from_previous.has_value()) << what;
    if (a[i].cam_from_previous) {
      EXPECT_LT((b[i].cam_from_previous->matrix() - a[i].cam_from_previous->matrix()).norm(), 1e-9)
          << what << " T_cn_cnm1\n"
          << b[i].cam_from_previous->matrix();
    }
  }
}

void ExpectCheckClean(const std::string& out, const TempDir& temp) {
  const auto r = RunShell(Flue("check " + out + " --json"), temp);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["errors"], 0) << r.out;
}

void ExpectImagesFaithful(const std::string& flight, const std::string& out, Pixels pixels,
                          int frames) {
  for (const char* cam : {"cam0", "cam1"}) {
    const std::string source_dir = flight + "/mav0/" + cam;
    const std::string imported_dir = out + "/mav0/" + cam;
    const auto source = ReadCsv(source_dir + "/data.csv");
    const auto imported = ReadCsv(imported_dir + "/data.csv");
    const std::size_t n = frames < 0 ? source.size() : static_cast<std::size_t>(frames);
    ASSERT_GE(imported.size(), n) << cam;
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(imported[i][0], source[i][0]) << cam << " frame " << i << ": stamp";
      const std::string what = imported_dir + "/data/" + imported[i][1];
      const cv::Mat src = cv::imread(source_dir + "/data/" + source[i][1]);
      ExpectImageFaithful(src, cv::imread(what, cv::IMREAD_UNCHANGED), pixels, what);
    }
  }
}

void ExpectCsvRowsEqual(const std::string& a, const std::string& b, int rows, double tolerance) {
  const auto ra = ReadCsv(a);
  const auto rb = ReadCsv(b);
  const std::size_t n = rows < 0 ? ra.size() : static_cast<std::size_t>(rows);
  ASSERT_GE(rb.size(), n) << b << " has fewer rows than " << a;
  if (rows < 0) {
    EXPECT_EQ(rb.size(), ra.size()) << b;
  }
  int bad = 0;
  for (std::size_t i = 0; i < n && bad < 5; ++i) {
    ASSERT_EQ(ra[i].size(), rb[i].size()) << b << " row " << i;
    ASSERT_EQ(ra[i][0], rb[i][0]) << b << " row " << i << ": stamp";
    const bool pose = ra[i].size() == 8;  // t, p xyz, q wxyz
    double sign = 1;
    if (pose && std::stod(ra[i][4]) * std::stod(rb[i][4]) < 0) sign = -1;
    for (std::size_t k = 1; k < ra[i].size(); ++k) {
      const double x = std::stod(ra[i][k]);
      const double y = (pose && k >= 4 ? sign : 1) * std::stod(rb[i][k]);
      if (std::abs(x - y) > tolerance * std::max(1.0, std::abs(x))) {
        ADD_FAILURE() << b << " row " << i << " column " << k << ": " << rb[i][k] << " vs "
                      << ra[i][k] << " in " << a;
        ++bad;
      }
    }
  }
}

void ExpectSameFastResult(const std::string& flight, const std::string& out, const TempDir& temp) {
  const std::string fast_source = temp / "fast_source", fast_imported = temp / "fast_imported";
  const auto fast = [&](const std::string& in, const std::string& result) {
    const auto r = RunShell(Flue("fast " + in + " --out " + result), temp);
    EXPECT_EQ(r.exit_code, 0) << in << "\n" << r.out << r.err;
    return r.exit_code == 0;
  };
  if (!fast(flight, fast_source) || !fast(out, fast_imported)) return;
  ExpectCsvRowsEqual(fast_source + "/trajectory.csv", fast_imported + "/trajectory.csv", -1, 1e-9);
  const io::Mesh a = io::ReadMeshFile(fast_source + "/mesh.ply");
  const io::Mesh b = io::ReadMeshFile(fast_imported + "/mesh.ply");
  ASSERT_FALSE(a.faces.empty());
  ASSERT_EQ(b.vertices.size(), a.vertices.size());
  ASSERT_EQ(b.faces.size(), a.faces.size());
  float max_m = 0;
  for (std::size_t i = 0; i < a.vertices.size(); ++i)
    max_m = std::max(max_m, (a.vertices[i] - b.vertices[i]).cwiseAbs().maxCoeff());
  EXPECT_LT(max_m, 1e-6f) << "mesh vertices moved";
  EXPECT_TRUE(a.faces == b.faces) << "mesh faces differ";
}

void ExpectFaithfulImport(const std::string& flight, const std::string& out,
                          const nlohmann::json& s, Pixels pixels, const TempDir& temp) {
  ASSERT_FALSE(s.is_null());
  EXPECT_EQ(s["frames"], nlohmann::json({20, 20}));
  EXPECT_EQ(s["stereo_pairs"], 20);
  EXPECT_EQ(s["imu_rows"], 581);
  EXPECT_EQ(s["poses"], 291);
  EXPECT_EQ(s["recording"]["problems"].size(), 0u) << s["recording"]["problems"].dump();
  ExpectCheckClean(out, temp);
  ExpectImagesFaithful(flight, out, pixels);
  ExpectCsvRowsEqual(flight + "/mav0/imu0/data.csv", out + "/mav0/imu0/data.csv");
  ExpectCsvRowsEqual(flight + "/poses.csv", out + "/poses.csv");
  ExpectCsvRowsEqual(flight + "/poses.csv", out + "/trajectories/laser_pose.csv");
  ExpectCsvRowsEqual(OdomSource(flight), out + "/trajectories/filter_odom.csv");
}

}  // namespace flue::import::testing
