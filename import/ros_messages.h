#pragma once

// The ROS 2 messages flue imports, decoded from CDR (cdr_reader.h) field by field
// in the order of their .msg definitions (hand-written: a fixed handful of types,
// so no .msg/.idl parser). std_msgs/Header = builtin_interfaces/Time{int32 sec,
// uint32 nanosec} + string frame_id.

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "import/cdr_reader.h"
#include "io/trajectory.h"

namespace flue::import {

enum class RosType {
  kUnknown,
  kImage,                      // sensor_msgs/msg/Image
  kCompressedImage,            // sensor_msgs/msg/CompressedImage
  kImu,                        // sensor_msgs/msg/Imu
  kPoseStamped,                // geometry_msgs/msg/PoseStamped
  kPoseWithCovarianceStamped,  // geometry_msgs/msg/PoseWithCovarianceStamped
  kOdometry,                   // nav_msgs/msg/Odometry
};

// From a schema name, "sensor_msgs/msg/Image" (ROS 2) or "sensor_msgs/Image".
RosType RosTypeOf(const std::string& schema_name);
bool IsImageType(RosType type);
bool IsPoseType(RosType type);

struct RosHeader {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::string frame_id;
  std::int64_t StampNs() const { return std::int64_t{sec} * 1'000'000'000 + nanosec; }
};

struct RosImage {
  RosHeader header;
  std::uint32_t height = 0, width = 0;
  std::string encoding;  // "mono8", "rgb8", "bayer_rggb8", ...
  std::uint8_t is_bigendian = 0;
  std::uint32_t step = 0;              // bytes per row
  std::span<const std::uint8_t> data;  // points into the message
};

struct RosCompressedImage {
  RosHeader header;
  std::string format;  // "jpeg", "png", "rgb8; jpeg compressed bgr8", ...
  std::span<const std::uint8_t> data;
};

struct RosImu {
  RosHeader header;
  std::array<double, 3> angular_velocity{};     // rad/s, in header.frame_id
  std::array<double, 3> linear_acceleration{};  // m/s^2
};

struct RosPose {
  RosHeader header;
  std::array<double, 3> position{};
  std::array<double, 4> orientation_xyzw{0, 0, 0, 1};
};

// Each throws flue::InputError (from CdrReader) when the payload is too short.
RosImage DecodeImage(CdrReader& cdr);
RosCompressedImage DecodeCompressedImage(CdrReader& cdr);
RosImu DecodeImu(CdrReader& cdr);
// PoseStamped, PoseWithCovarianceStamped or Odometry: the header and pose.
RosPose DecodePose(RosType type, CdrReader& cdr);

// world_from_body of a decoded pose; flue::InputError for a zero quaternion.
io::StampedPose ToStampedPose(const RosPose& pose);

}  // namespace flue::import
