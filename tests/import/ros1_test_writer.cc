// C++17: the generated ROS 1 message headers use std::allocator<void>::rebind.

#include "tests/import/ros1_test_writer.h"

#include <cmath>

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/import/import_flight.h"

namespace flue::import::testing {

namespace {

ros::Time Time(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(ns));
  return t;
}

geometry_msgs::TransformStamped Transform(const std::string& parent, const std::string& child,
                                          std::int64_t t, double x, double y, double z,
                                          double yaw) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = Time(t);
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform.translation.x = x;
  m.transform.translation.y = y;
  m.transform.translation.z = z;
  m.transform.rotation.z = std::sin(yaw / 2);
  m.transform.rotation.w = std::cos(yaw / 2);
  return m;
}

}  // namespace

Ros1Flight WriteFlightBag(const std::string& path, const Ros1FlightOptions& o) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(o.compression == "bz2"   ? rosbag::compression::BZ2
                     : o.compression == "lz4" ? rosbag::compression::LZ4
                                              : rosbag::compression::Uncompressed);
  bag.setChunkThreshold(o.chunk_bytes);
  Ros1Flight rec;
  cv::RNG rng(7);
  const std::string image_topic[2] = {
      o.compressed_images ? "/cam0/image_raw/compressed" : "/cam0/image_raw",
      o.compressed_images ? "/cam1/image_raw/compressed" : "/cam1/image_raw"};
  int image_count[2] = {0, 0};
  if (o.tf_static) {
    // imu -> cam0: cam0 sits 0 m from the IMU, cam1 0.1 m below cam0 (T_cam_imu of
    // WriteFlightCamchain: cam_from_imu translation (0, c * 0.1, 0)).
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(Transform("imu", "cam0", kStartNs - 200'000'000, 0, 0, 0, 0));
    tf.transforms.push_back(Transform("cam0", "cam1", kStartNs - 200'000'000, 0, -0.1,
                                      o.cam1_height, 0));
    if (o.tf_dynamic)
      tf.transforms.push_back(Transform("base_link", "imu", kStartNs - 200'000'000, 0.05, 0, 0,
                                        0));
    bag.write("/tf_static", Time(kStartNs - 200'000'000), tf);
  }
  for (int step = -20; step <= (kFrames - 1) * 20 + 20; ++step) {
    const std::int64_t t = kStartNs + step * 5'000'000ll;
    const double s = step * 0.005;
    sensor_msgs::Imu imu;
    imu.header.stamp = Time(t);
    imu.header.frame_id = "imu";
    imu.angular_velocity.x = 0.01 * step;
    imu.angular_velocity.y = 0.2;
    imu.angular_velocity.z = -0.3;
    imu.linear_acceleration.x = 0.1;
    imu.linear_acceleration.y = 9.81;
    imu.linear_acceleration.z = std::sin(s);
    bag.write("/imu", Time(t), imu);
    ++rec.imu;
    if (step % 4 == 0) {
      geometry_msgs::PoseStamped pose;
      pose.header.stamp = Time(t);
      pose.header.frame_id = "world";
      pose.pose.position.x = std::cos(s);
      pose.pose.position.y = std::sin(s);
      pose.pose.position.z = 0.3 * s;
      pose.pose.orientation.z = std::sin(s / 2);
      pose.pose.orientation.w = std::cos(s / 2);
      bag.write("/vehicle/pose", Time(t), pose);
      nav_msgs::Odometry odom;
      odom.header = pose.header;
      odom.header.stamp = Time(t + 1000);
      odom.child_frame_id = o.odom_child;
      odom.pose.pose = pose.pose;
      bag.write("/odom", Time(t + 1000), odom);
      if (o.tf_dynamic) {
        tf2_msgs::TFMessage tf;
        tf.transforms.push_back(Transform("odom", "base_link", t, std::cos(s), std::sin(s),
                                          0.3 * s, s));
        bag.write("/tf", Time(t), tf);
      }
      ++rec.poses;
    }
    if (step % 50 == 0) {
      std_msgs::String diag;
      diag.data = "ok";
      bag.write("/diagnostics", Time(t), diag);
    }
    if (step < 0 || step > (kFrames - 1) * 20 || step % 20 != 0) continue;
    for (int c = 0; c < 2; ++c) {
      cv::Mat bgr(40, 64, CV_8UC3);
      rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
      const std::int64_t received = t + c * 1'000'000;  // the bag's time
      std::int64_t stamp = received;                    // the header's
      const int index = image_count[c]++;
      if (c == 1 && index == o.backwards_at) stamp -= (std::int64_t{1} << 24) * 1'000'000'000;
      const bool bad = c == 0 && index == o.bad_step_at;
      if (c == 1 && index == o.backwards_at) {
      } else if (!bad) {
        (c == 0 ? rec.cam0_bgr : rec.cam1_bgr).push_back(bgr);
        (c == 0 ? rec.cam0_ns : rec.cam1_ns).push_back(stamp);
      }
      const std::string frame = "cam" + std::to_string(c);
      if (o.compressed_images) {
        sensor_msgs::CompressedImage m;
        m.header.stamp = Time(stamp);
        m.header.frame_id = frame;
        m.format = "png";
        cv::imencode(".png", bgr, m.data);
        bag.write(image_topic[c], Time(received), m);
      } else {
        sensor_msgs::Image m;
        m.header.stamp = Time(stamp);
        m.header.frame_id = frame;
        m.height = 40;
        m.width = bad ? 99 : 64;
        m.encoding = "rgb8";
        m.step = 64 * 3;
        cv::Mat rgb;
        cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
        m.data.assign(rgb.data, rgb.data + rgb.total() * rgb.elemSize());
        bag.write(image_topic[c], Time(received), m);
      }
      if (o.camera_info) {
        sensor_msgs::CameraInfo info;
        info.header.stamp = Time(stamp);
        info.header.frame_id = frame;
        info.height = 40;
        info.width = 64;
        info.distortion_model = o.distortion_model;
        info.D = o.distortion;
        info.K = {50, 0, 32, 0, 50, 20, 0, 0, 1};
        info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        // cam1 sits at y = -0.1 m in cam0 (cam1_from_cam0 translation (0, 0.1, 0)): Ty = -fy * -0.1.
        info.P = {50, 0, 32, 0, 0, 50, 20, c == 1 ? 50 * 0.1 : 0.0, 0, 0, 1, 0};
        bag.write("/cam" + std::to_string(c) + "/camera_info", Time(received), info);
      }
    }
  }
  bag.close();
  return rec;
}

}  // namespace flue::import::testing
