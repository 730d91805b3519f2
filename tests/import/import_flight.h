#pragma once

// A small stereo flight recorded as ROS 2 MCAP by the test writer: two rgb8
// image topics at 10 Hz (cam1 1 ms after cam0), an IMU at 200 Hz, a PoseStamped
// and an Odometry topic at 50 Hz, and a topic of a type flue does not read.

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tests/import/mcap_test_writer.h"

namespace flue::io {
struct Dataset;
}

namespace flue::import::testing {

struct FlightRecording {
  std::vector<cv::Mat> cam0_bgr, cam1_bgr;  // the pixels each PNG must hold
  std::vector<std::int64_t> cam0_ns, cam1_ns;
  std::size_t imu = 0, poses = 0;
  std::vector<WrittenChunk> chunks;
};

inline constexpr std::int64_t kStartNs = 1'700'000'000'000'000'000;
inline constexpr int kFrames = 12;

// `edit(topic, index, message)` may change a message before it is written.
using MessageEdit = void (*)(const std::string& topic, int index, Bytes& message);

// Where WriteFlight puts its messages (CDR payloads).
class MessageSink {
 public:
  virtual ~MessageSink() = default;
  virtual std::uint16_t AddChannel(const std::string& topic, const std::string& type) = 0;
  virtual void AddMessage(std::uint16_t channel, std::uint64_t log_time_ns,
                          const Bytes& message) = 0;
};

FlightRecording WriteFlight(MessageSink& sink, MessageEdit edit = nullptr);

FlightRecording WriteFlightMcap(const std::string& path, const McapWriterOptions& options,
                                MessageEdit edit = nullptr);

// Each camera of `flight` holds exactly the frames written: the stamps and,
// pixel for pixel, the 8-bit colour images (gtest expectations).
void ExpectExactFrames(const io::Dataset& flight, const std::vector<cv::Mat>& cam0_bgr,
                       const std::vector<std::int64_t>& cam0_ns,
                       const std::vector<cv::Mat>& cam1_bgr,
                       const std::vector<std::int64_t>& cam1_ns);

// A camchain.yaml for the flight's 64x40 cameras, 10 cm apart.
void WriteFlightCamchain(const std::string& path);

}  // namespace flue::import::testing
