#pragma once

// The import tests' flight as a ROS 1 bag written by Debian's rosbag_storage
// (rosbag::Bag) with the generated message types, a writer independent of
// flue's reader: the content of WriteFlightMcap (two rgb8 cameras 64x40 at 10 Hz,
// cam1 1 ms after cam0, IMU at 200 Hz, a PoseStamped and an Odometry at 50 Hz,
// a topic of a type flue does not read) plus each camera's CameraInfo and
// /tf_static with imu -> cam0 -> cam1. ros1_test_writer.cc is C++17 (the ROS 1
// headers are); keep this header C++17.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace flue::import::testing {

struct Ros1FlightOptions {
  std::string compression = "none";  // "none", "bz2", "lz4"
  std::uint32_t chunk_bytes = 768 * 1024;
  bool compressed_images = false;  // sensor_msgs/CompressedImage png on .../image_raw/compressed
  bool camera_info = true;
  std::string distortion_model = "plumb_bob";
  std::vector<double> distortion = {0.01, -0.002, 0.0005, -0.0003, 0};
  bool tf_static = true;
  bool tf_dynamic = false;  // /tf odom -> base_link at 50 Hz, base_link -> imu static
  std::string odom_child = "imu";  // /odom's child_frame_id
  double cam1_height = 0;          // /tf_static: cam1 this far above cam0 (IMU z)
  int bad_step_at = -1;     // cam0's message with a step that disagrees with its width
  int backwards_at = -1;    // cam1's message stamped 2^24 s earlier
};

struct Ros1Flight {
  std::vector<cv::Mat> cam0_bgr, cam1_bgr;
  std::vector<std::int64_t> cam0_ns, cam1_ns;
  std::size_t imu = 0, poses = 0;
  std::vector<std::uint64_t> chunk_offsets;  // not known to rosbag's writer; unused
};

Ros1Flight WriteFlightBag(const std::string& path, const Ros1FlightOptions& options);

}  // namespace flue::import::testing
