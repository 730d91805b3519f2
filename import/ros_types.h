#pragma once

// The ROS messages flue imports, as plain structs, whichever serialisation they
// came in: ROS 2's CDR (ros_messages.h decodes it by hand) or ROS 1's (the
// generated message headers decode it, ros1_messages.h). This header stays
// valid C++17: the ROS 1 headers do not compile as C++20 (they use
// std::allocator<void>::rebind), so ros1_messages.cc is built as C++17 and
// shares these structs with the rest.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace flue::import {

// Bytes owned elsewhere (the message buffer, or RosMessage::storage).
struct ByteView {
  const std::uint8_t* ptr = nullptr;
  std::size_t length = 0;
  const std::uint8_t* data() const { return ptr; }
  std::size_t size() const { return length; }
  const std::uint8_t* begin() const { return ptr; }
  const std::uint8_t* end() const { return ptr + length; }
};

enum class RosType {
  kUnknown,
  kImage,                      // sensor_msgs/Image
  kCompressedImage,            // sensor_msgs/CompressedImage
  kCameraInfo,                 // sensor_msgs/CameraInfo
  kImu,                        // sensor_msgs/Imu
  kPoseStamped,                // geometry_msgs/PoseStamped
  kPoseWithCovarianceStamped,  // geometry_msgs/PoseWithCovarianceStamped
  kTransformStamped,           // geometry_msgs/TransformStamped
  kOdometry,                   // nav_msgs/Odometry
  kTfMessage,                  // tf2_msgs/TFMessage (/tf, /tf_static)
};

// From a type name, ROS 2 ("sensor_msgs/msg/Image") or ROS 1 ("sensor_msgs/Image").
RosType RosTypeOf(const std::string& type_name);
bool IsImageType(RosType type);
bool IsPoseType(RosType type);  // a world_from_body per message

struct RosHeader {
  std::int64_t sec = 0;  // ROS 2: int32, ROS 1: uint32
  std::uint32_t nanosec = 0;
  std::string frame_id;
  std::int64_t StampNs() const { return sec * 1'000'000'000 + nanosec; }
};

struct RosImage {
  RosHeader header;
  std::uint32_t height = 0, width = 0;
  std::string encoding;  // "mono8", "rgb8", "bayer_rggb8", ...
  std::uint8_t is_bigendian = 0;
  std::uint32_t step = 0;  // bytes per row
  ByteView data;
};

struct RosCompressedImage {
  RosHeader header;
  std::string format;  // "jpeg", "png", "rgb8; jpeg compressed bgr8", ...
  ByteView data;
};

struct RosCameraInfo {
  RosHeader header;
  std::uint32_t height = 0, width = 0;
  std::string distortion_model;  // "plumb_bob", "equidistant", "rational_polynomial", ...
  std::vector<double> d;
  std::array<double, 9> k{};   // row-major intrinsics
  std::array<double, 9> r{};   // rectification rotation
  std::array<double, 12> p{};  // projection
};

struct RosImu {
  RosHeader header;
  std::array<double, 3> angular_velocity{};     // rad/s, in header.frame_id
  std::array<double, 3> linear_acceleration{};  // m/s^2
};

// A pose (PoseStamped, PoseWithCovarianceStamped, Odometry) or a transform
// (TransformStamped): header.frame_id's frame from child_frame_id's (the body).
struct RosPose {
  RosHeader header;
  std::string child_frame_id;  // Odometry and TransformStamped; empty otherwise
  std::array<double, 3> position{};
  std::array<double, 4> orientation_xyzw{0, 0, 0, 1};
};

struct RosTfMessage {
  std::vector<RosPose> transforms;  // each a TransformStamped
};

// One decoded message of any of the types above; the ByteViews point into the
// payload it was decoded from or into `storage`.
struct RosMessage {
  RosType type = RosType::kUnknown;
  RosImage image;
  RosCompressedImage compressed;
  RosCameraInfo camera_info;
  RosImu imu;
  RosPose pose;
  RosTfMessage tf;
  std::vector<std::uint8_t> storage;

  // The header of what was decoded (the first transform's for a TFMessage).
  const RosHeader& header() const;
};

}  // namespace flue::import
