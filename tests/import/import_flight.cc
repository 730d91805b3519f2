#include "tests/import/import_flight.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/dataset.h"
#include "io/kalibr.h"

namespace flue::import::testing {

namespace {

class McapSink : public MessageSink {
 public:
  McapSink(const std::string& path, const McapWriterOptions& options) : w_(path, options) {}
  std::uint16_t AddChannel(const std::string& topic, const std::string& type) override {
    return w_.AddChannel(topic, type);
  }
  void AddMessage(std::uint16_t channel, std::uint64_t t, const Bytes& message) override {
    w_.AddMessage(channel, t, message);
  }
  McapTestWriter w_;
};

}  // namespace

FlightRecording WriteFlightMcap(const std::string& path, const McapWriterOptions& options,
                                MessageEdit edit) {
  McapSink sink(path, options);
  FlightRecording rec = WriteFlight(sink, edit);
  sink.w_.Finish();
  rec.chunks = sink.w_.chunks();
  return rec;
}

FlightRecording WriteFlight(MessageSink& w, MessageEdit edit) {
  const std::uint16_t diag = w.AddChannel("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray");
  const std::uint16_t cam0 = w.AddChannel("/cam0/image_raw", "sensor_msgs/msg/Image");
  const std::uint16_t cam1 = w.AddChannel("/cam1/image_raw", "sensor_msgs/msg/Image");
  const std::uint16_t imu = w.AddChannel("/imu", "sensor_msgs/msg/Imu");
  const std::uint16_t pose = w.AddChannel("/vehicle/pose", "geometry_msgs/msg/PoseStamped");
  const std::uint16_t odom = w.AddChannel("/odom", "nav_msgs/msg/Odometry");
  FlightRecording rec;
  cv::RNG rng(7);
  int counts[8] = {};
  auto put = [&](std::uint16_t ch, const std::string& topic, std::int64_t t, Bytes msg) {
    if (edit) edit(topic, counts[ch], msg);
    ++counts[ch];
    w.AddMessage(ch, static_cast<std::uint64_t>(t), msg);
  };
  // 5 ms steps from 100 ms before the first frame to 100 ms after the last.
  for (int step = -20; step <= (kFrames - 1) * 20 + 20; ++step) {
    const std::int64_t t = kStartNs + step * 5'000'000ll;
    const double s = step * 0.005;
    const double gyro[3] = {0.01 * step, 0.2, -0.3}, accel[3] = {0.1, 9.81, std::sin(s)};
    put(imu, "/imu", t, ImuMessage(t, gyro, accel));
    ++rec.imu;
    if (step % 4 == 0) {
      const double xyz[3] = {std::cos(s), std::sin(s), 0.3 * s};
      const double q[4] = {0, 0, std::sin(s / 2), std::cos(s / 2)};
      put(pose, "/vehicle/pose", t, PoseMessage("geometry_msgs/msg/PoseStamped", t, xyz, q));
      put(odom, "/odom", t + 1000, PoseMessage("nav_msgs/msg/Odometry", t + 1000, xyz, q, false));
      ++rec.poses;
    }
    if (step % 50 == 0) put(diag, "/diagnostics", t, CdrWriter().Finish());
    if (step >= 0 && step <= (kFrames - 1) * 20 && step % 20 == 0) {
      for (int c = 0; c < 2; ++c) {
        cv::Mat bgr(40, 64, CV_8UC3);
        rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
        cv::Mat rgb;
        cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
        const std::int64_t stamp = t + c * 1'000'000;
        (c == 0 ? rec.cam0_bgr : rec.cam1_bgr).push_back(bgr);
        (c == 0 ? rec.cam0_ns : rec.cam1_ns).push_back(stamp);
        put(c == 0 ? cam0 : cam1, c == 0 ? "/cam0/image_raw" : "/cam1/image_raw", stamp,
            ImageMessage(stamp, rgb, "rgb8"));
      }
    }
  }
  return rec;
}

void ExpectExactFrames(const io::Dataset& flight, const std::vector<cv::Mat>& cam0_bgr,
                       const std::vector<std::int64_t>& cam0_ns,
                       const std::vector<cv::Mat>& cam1_bgr,
                       const std::vector<std::int64_t>& cam1_ns) {
  ASSERT_EQ(flight.cameras.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    const auto& truth = c == 0 ? cam0_bgr : cam1_bgr;
    const auto& stamps = c == 0 ? cam0_ns : cam1_ns;
    ASSERT_EQ(flight.cameras[c].frames.size(), truth.size()) << "cam" << c;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      EXPECT_EQ(flight.cameras[c].frames.frames()[i].t_ns, stamps[i]);
      const cv::Mat png = cv::imread(flight.cameras[c].frames.PathOf(i), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(png.type(), CV_8UC3);
      EXPECT_EQ(cv::norm(png, truth[i], cv::NORM_INF), 0) << "cam" << c << " frame " << i;
    }
  }
}

void WriteFlightCamchain(const std::string& path) {
  std::vector<io::CameraCalibration> cameras(2);
  for (int c = 0; c < 2; ++c) {
    cameras[c].name = "cam" + std::to_string(c);
    cameras[c].camera = io::Camera(64, 40, {50, 50, 32, 20});
    cameras[c].has_cam_from_body = true;
    cameras[c].cam_from_body.translation() = Eigen::Vector3d(0, c * 0.1, 0);
    cameras[c].rate_hz = 10;
  }
  Eigen::Isometry3d cam1_from_cam0 = Eigen::Isometry3d::Identity();
  cam1_from_cam0.translation() = Eigen::Vector3d(0, 0.1, 0);
  cameras[1].cam_from_previous = cam1_from_cam0;
  io::WriteCamchain(path, cameras);
}

}  // namespace flue::import::testing
