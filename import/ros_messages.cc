#include "import/ros_messages.h"

#include <cmath>

#include "io/error.h"

namespace flue::import {

RosType RosTypeOf(const std::string& schema_name) {
  std::string name = schema_name;
  if (const auto at = name.find("/msg/"); at != std::string::npos) name.erase(at, 4);
  if (name == "sensor_msgs/Image") return RosType::kImage;
  if (name == "sensor_msgs/CompressedImage") return RosType::kCompressedImage;
  if (name == "sensor_msgs/Imu") return RosType::kImu;
  if (name == "geometry_msgs/PoseStamped") return RosType::kPoseStamped;
  if (name == "geometry_msgs/PoseWithCovarianceStamped") return RosType::kPoseWithCovarianceStamped;
  if (name == "nav_msgs/Odometry") return RosType::kOdometry;
  return RosType::kUnknown;
}

bool IsImageType(RosType type) {
  return type == RosType::kImage || type == RosType::kCompressedImage;
}

bool IsPoseType(RosType type) {
  return type == RosType::kPoseStamped || type == RosType::kPoseWithCovarianceStamped ||
         type == RosType::kOdometry;
}

namespace {

RosHeader DecodeHeader(CdrReader& cdr) {
  RosHeader h;
  h.sec = cdr.I32();
  h.nanosec = cdr.U32();
  h.frame_id = cdr.String();
  return h;
}

// geometry_msgs/Pose: Point position {x, y, z}, Quaternion orientation {x, y, z, w}.
void DecodePoseBody(CdrReader& cdr, RosPose& pose) {
  cdr.F64s(pose.position.data(), 3);
  cdr.F64s(pose.orientation_xyzw.data(), 4);
}

}  // namespace

RosImage DecodeImage(CdrReader& cdr) {
  RosImage m;
  m.header = DecodeHeader(cdr);
  m.height = cdr.U32();
  m.width = cdr.U32();
  m.encoding = cdr.String();
  m.is_bigendian = cdr.U8();
  m.step = cdr.U32();
  m.data = cdr.ByteSequence();
  return m;
}

RosCompressedImage DecodeCompressedImage(CdrReader& cdr) {
  RosCompressedImage m;
  m.header = DecodeHeader(cdr);
  m.format = cdr.String();
  m.data = cdr.ByteSequence();
  return m;
}

RosImu DecodeImu(CdrReader& cdr) {
  RosImu m;
  m.header = DecodeHeader(cdr);
  double skip[9];
  cdr.F64s(skip, 4);  // orientation
  cdr.F64s(skip, 9);  // orientation_covariance
  cdr.F64s(m.angular_velocity.data(), 3);
  cdr.F64s(skip, 9);
  cdr.F64s(m.linear_acceleration.data(), 3);
  cdr.F64s(skip, 9);
  return m;
}

RosPose DecodePose(RosType type, CdrReader& cdr) {
  RosPose pose;
  pose.header = DecodeHeader(cdr);
  if (type == RosType::kOdometry) cdr.String();  // child_frame_id
  DecodePoseBody(cdr, pose);
  // The covariances (and Odometry's twist) follow; nothing of them is needed.
  return pose;
}

io::StampedPose ToStampedPose(const RosPose& pose) {
  const auto& q = pose.orientation_xyzw;
  const Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
  const double norm = rotation.norm();
  if (!(norm > 1e-6) || !std::isfinite(norm))
    throw InputError("orientation quaternion of norm " + std::to_string(norm) +
                     " is not a rotation");
  io::StampedPose out;
  out.t_ns = pose.header.StampNs();
  out.world_from_body.linear() = rotation.normalized().toRotationMatrix();
  out.world_from_body.translation() =
      Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]);
  return out;
}

}  // namespace flue::import
