// Built as C++17 (import/CMakeLists.txt): the generated ROS 1 headers below use
// std::allocator<void>::rebind, which C++20 removed.

#include "import/ros1_messages.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>

#include <ros/serialization.h>

#include "io/error.h"

namespace flue::import::ros1 {

namespace {

template <typename Message>
Message Deserialize(const std::uint8_t* data, std::size_t size) {
  Message m;
  // IStream only reads; the const_cast is the library's signature.
  ros::serialization::IStream stream(const_cast<std::uint8_t*>(data),
                                     static_cast<std::uint32_t>(size));
  try {
    ros::serialization::deserialize(stream, m);
  } catch (const ros::serialization::StreamOverrunException& e) {
    throw InputError(std::string("ROS 1 message of ") + std::to_string(size) +
                     " bytes is too short for its type: " + e.what());
  } catch (const std::bad_alloc&) {
    throw InputError("ROS 1 message of " + std::to_string(size) +
                     " bytes declares an array larger than memory (corrupt)");
  } catch (const std::length_error&) {
    throw InputError("ROS 1 message of " + std::to_string(size) +
                     " bytes declares an array larger than memory (corrupt)");
  }
  return m;
}

RosHeader Header(const std_msgs::Header& h) {
  RosHeader out;
  out.sec = h.stamp.sec;
  out.nanosec = h.stamp.nsec;
  out.frame_id = h.frame_id;
  return out;
}

void Pose(const geometry_msgs::Pose& p, RosPose& out) {
  out.position = {p.position.x, p.position.y, p.position.z};
  out.orientation_xyzw = {p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w};
}

RosPose Transform(const geometry_msgs::TransformStamped& t) {
  RosPose out;
  out.header = Header(t.header);
  out.child_frame_id = t.child_frame_id;
  const geometry_msgs::Transform& x = t.transform;
  out.position = {x.translation.x, x.translation.y, x.translation.z};
  out.orientation_xyzw = {x.rotation.x, x.rotation.y, x.rotation.z, x.rotation.w};
  return out;
}

// Moves a message's byte array into the storage the ByteView points into.
ByteView Keep(std::vector<std::uint8_t>& bytes, RosMessage& out) {
  out.storage = std::move(bytes);
  return {out.storage.data(), out.storage.size()};
}

}  // namespace

void Decode(RosType type, const std::uint8_t* data, std::size_t size, RosMessage& out) {
  out.type = type;
  switch (type) {
    case RosType::kImage: {
      auto m = Deserialize<sensor_msgs::Image>(data, size);
      RosImage& i = out.image;
      i.header = Header(m.header);
      i.height = m.height;
      i.width = m.width;
      i.encoding = m.encoding;
      i.is_bigendian = m.is_bigendian;
      i.step = m.step;
      i.data = Keep(m.data, out);
      return;
    }
    case RosType::kCompressedImage: {
      auto m = Deserialize<sensor_msgs::CompressedImage>(data, size);
      out.compressed.header = Header(m.header);
      out.compressed.format = m.format;
      out.compressed.data = Keep(m.data, out);
      return;
    }
    case RosType::kCameraInfo: {
      const auto m = Deserialize<sensor_msgs::CameraInfo>(data, size);
      RosCameraInfo& c = out.camera_info;
      c.header = Header(m.header);
      c.height = m.height;
      c.width = m.width;
      c.distortion_model = m.distortion_model;
      c.d.assign(m.D.begin(), m.D.end());
      std::copy(m.K.begin(), m.K.end(), c.k.begin());
      std::copy(m.R.begin(), m.R.end(), c.r.begin());
      std::copy(m.P.begin(), m.P.end(), c.p.begin());
      return;
    }
    case RosType::kImu: {
      const auto m = Deserialize<sensor_msgs::Imu>(data, size);
      out.imu.header = Header(m.header);
      out.imu.angular_velocity = {m.angular_velocity.x, m.angular_velocity.y,
                                  m.angular_velocity.z};
      out.imu.linear_acceleration = {m.linear_acceleration.x, m.linear_acceleration.y,
                                     m.linear_acceleration.z};
      return;
    }
    case RosType::kPoseStamped: {
      const auto m = Deserialize<geometry_msgs::PoseStamped>(data, size);
      out.pose.header = Header(m.header);
      Pose(m.pose, out.pose);
      return;
    }
    case RosType::kPoseWithCovarianceStamped: {
      const auto m = Deserialize<geometry_msgs::PoseWithCovarianceStamped>(data, size);
      out.pose.header = Header(m.header);
      Pose(m.pose.pose, out.pose);
      return;
    }
    case RosType::kOdometry: {
      const auto m = Deserialize<nav_msgs::Odometry>(data, size);
      out.pose.header = Header(m.header);
      out.pose.child_frame_id = m.child_frame_id;
      Pose(m.pose.pose, out.pose);
      return;
    }
    case RosType::kTransformStamped:
      out.pose = Transform(Deserialize<geometry_msgs::TransformStamped>(data, size));
      return;
    case RosType::kTfMessage: {
      const auto m = Deserialize<tf2_msgs::TFMessage>(data, size);
      out.tf.transforms.clear();
      for (const auto& t : m.transforms) out.tf.transforms.push_back(Transform(t));
      return;
    }
    case RosType::kUnknown: break;
  }
  throw InputError("not a message type flue reads");
}

}  // namespace flue::import::ros1
