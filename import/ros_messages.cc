#include "import/ros_messages.h"

#include <cmath>

#include "import/ros1_messages.h"
#include "io/error.h"

namespace flue::import {

RosType RosTypeOf(const std::string& type_name) {
  std::string name = type_name;
  if (const auto at = name.find("/msg/"); at != std::string::npos) name.erase(at, 4);
  if (name == "sensor_msgs/Image") return RosType::kImage;
  if (name == "sensor_msgs/CompressedImage") return RosType::kCompressedImage;
  if (name == "sensor_msgs/CameraInfo") return RosType::kCameraInfo;
  if (name == "sensor_msgs/Imu") return RosType::kImu;
  if (name == "geometry_msgs/PoseStamped") return RosType::kPoseStamped;
  if (name == "geometry_msgs/PoseWithCovarianceStamped") return RosType::kPoseWithCovarianceStamped;
  if (name == "geometry_msgs/TransformStamped") return RosType::kTransformStamped;
  if (name == "nav_msgs/Odometry") return RosType::kOdometry;
  if (name == "tf2_msgs/TFMessage") return RosType::kTfMessage;
  return RosType::kUnknown;
}

bool IsImageType(RosType type) {
  return type == RosType::kImage || type == RosType::kCompressedImage;
}

bool IsPoseType(RosType type) {
  return type == RosType::kPoseStamped || type == RosType::kPoseWithCovarianceStamped ||
         type == RosType::kOdometry || type == RosType::kTransformStamped;
}

const RosHeader& RosMessage::header() const {
  static const RosHeader kNone;
  switch (type) {
    case RosType::kImage: return image.header;
    case RosType::kCompressedImage: return compressed.header;
    case RosType::kCameraInfo: return camera_info.header;
    case RosType::kImu: return imu.header;
    case RosType::kTfMessage: return tf.transforms.empty() ? kNone : tf.transforms[0].header;
    case RosType::kUnknown: return kNone;
    default: return pose.header;
  }
}

namespace {

RosHeader DecodeHeader(CdrReader& cdr) {
  RosHeader h;
  h.sec = cdr.I32();
  h.nanosec = cdr.U32();
  h.frame_id = cdr.String();
  return h;
}

ByteView View(std::span<const std::uint8_t> bytes) { return {bytes.data(), bytes.size()}; }

// geometry_msgs/Pose: Point position {x, y, z}, Quaternion orientation {x, y, z, w};
// geometry_msgs/Transform: Vector3 translation, Quaternion rotation: the same layout.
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
  m.data = View(cdr.ByteSequence());
  return m;
}

RosCompressedImage DecodeCompressedImage(CdrReader& cdr) {
  RosCompressedImage m;
  m.header = DecodeHeader(cdr);
  m.format = cdr.String();
  m.data = View(cdr.ByteSequence());
  return m;
}

RosCameraInfo DecodeCameraInfo(CdrReader& cdr) {
  RosCameraInfo m;
  m.header = DecodeHeader(cdr);
  m.height = cdr.U32();
  m.width = cdr.U32();
  m.distortion_model = cdr.String();
  const std::uint32_t n = cdr.U32();
  if (n > cdr.remaining() / 8)
    throw InputError("CameraInfo: " + std::to_string(n) + " distortion coefficients do not fit in " +
                     std::to_string(cdr.remaining()) + " bytes");
  m.d.resize(n);
  cdr.F64s(m.d.data(), m.d.size());
  cdr.F64s(m.k.data(), 9);
  cdr.F64s(m.r.data(), 9);
  cdr.F64s(m.p.data(), 12);
  // binning_x, binning_y and the RegionOfInterest follow; flue needs none of them.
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
  if (type == RosType::kOdometry || type == RosType::kTransformStamped)
    pose.child_frame_id = cdr.String();
  DecodePoseBody(cdr, pose);
  // The covariances (and Odometry's twist) follow; nothing of them is needed.
  return pose;
}

RosTfMessage DecodeTfMessage(CdrReader& cdr) {
  RosTfMessage m;
  const std::uint32_t n = cdr.U32();
  // Each TransformStamped takes at least 4 + 4 + 4 + 4 + 56 bytes: a count beyond
  // what the payload can hold is a corrupt message, not a reason to allocate.
  if (n > cdr.remaining() / 72)
    throw InputError("TFMessage: " + std::to_string(n) + " transforms do not fit in " +
                     std::to_string(cdr.remaining()) + " bytes");
  m.transforms.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i)
    m.transforms.push_back(DecodePose(RosType::kTransformStamped, cdr));
  return m;
}

bool IsKnownEncoding(const std::string& encoding) {
  return encoding == "cdr" || encoding == "ros1";
}

RosMessage DecodeMessage(RosType type, const std::string& encoding,
                         std::span<const std::uint8_t> payload) {
  RosMessage m;
  m.type = type;
  if (encoding == "ros1") {
    ros1::Decode(type, payload.data(), payload.size(), m);
    return m;
  }
  if (encoding != "cdr")
    throw InputError("message encoding '" + encoding + "' is not one flue reads (cdr, ros1)");
  CdrReader cdr(payload);
  switch (type) {
    case RosType::kImage: m.image = DecodeImage(cdr); break;
    case RosType::kCompressedImage: m.compressed = DecodeCompressedImage(cdr); break;
    case RosType::kCameraInfo: m.camera_info = DecodeCameraInfo(cdr); break;
    case RosType::kImu: m.imu = DecodeImu(cdr); break;
    case RosType::kTfMessage: m.tf = DecodeTfMessage(cdr); break;
    case RosType::kUnknown: throw InputError("not a message type flue reads");
    default: m.pose = DecodePose(type, cdr); break;
  }
  return m;
}

io::StampedPose ToStampedPose(const RosPose& pose) {
  const auto& q = pose.orientation_xyzw;
  const Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
  const double norm = rotation.norm();
  if (!(norm > 1e-6) || !std::isfinite(norm))
    throw InputError("orientation quaternion of norm " + std::to_string(norm) +
                     " is not a rotation");
  for (double v : pose.position)
    if (!std::isfinite(v)) throw InputError("position is not finite");
  io::StampedPose out;
  out.t_ns = pose.header.StampNs();
  out.world_from_body.linear() = rotation.normalized().toRotationMatrix();
  out.world_from_body.translation() =
      Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]);
  return out;
}

}  // namespace flue::import
