#pragma once

// ROS 2 messages decoded from CDR (cdr_reader.h) field by field in the order of
// their .msg definitions (hand-written: a fixed handful of types, so no .msg/.idl
// parser). std_msgs/Header = builtin_interfaces/Time{int32 sec, uint32 nanosec}
// + string frame_id. DecodeMessage dispatches on the message encoding: "cdr"
// here, "ros1" to the generated ROS 1 headers (ros1_messages.h).

#include <span>
#include <string>

#include "import/cdr_reader.h"
#include "import/ros_types.h"
#include "io/trajectory.h"

namespace flue::import {

// Each throws flue::InputError (from CdrReader) when the payload is too short.
RosImage DecodeImage(CdrReader& cdr);
RosCompressedImage DecodeCompressedImage(CdrReader& cdr);
RosCameraInfo DecodeCameraInfo(CdrReader& cdr);
RosImu DecodeImu(CdrReader& cdr);
// PoseStamped, PoseWithCovarianceStamped, Odometry or TransformStamped: the
// header, the child frame where the type has one, and the pose.
RosPose DecodePose(RosType type, CdrReader& cdr);
RosTfMessage DecodeTfMessage(CdrReader& cdr);

// True for the message encodings DecodeMessage reads: "cdr" (ROS 2) and "ros1".
bool IsKnownEncoding(const std::string& encoding);

// A message of `type` (not kUnknown) in `encoding`. flue::InputError for a
// payload that does not decode as that type or an unknown encoding.
RosMessage DecodeMessage(RosType type, const std::string& encoding,
                         std::span<const std::uint8_t> payload);

// world_from_body of a decoded pose; flue::InputError for a zero quaternion.
io::StampedPose ToStampedPose(const RosPose& pose);

}  // namespace flue::import
