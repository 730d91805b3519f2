#include "tests/bench/ros1_bench_writer.h"

#include <rosbag/bag.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

namespace flue::bench {

void WriteBenchBag(const std::string& path, int pairs, const cv::Mat pictures[2],
                   const std::string& encoding, const std::string& compression) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(compression == "bz2"   ? rosbag::compression::BZ2
                     : compression == "lz4" ? rosbag::compression::LZ4
                                            : rosbag::compression::Uncompressed);
  bag.setChunkThreshold(4 << 20);
  sensor_msgs::Image image[2];
  for (int c = 0; c < 2; ++c) {
    image[c].height = static_cast<std::uint32_t>(pictures[c].rows);
    image[c].width = static_cast<std::uint32_t>(pictures[c].cols);
    image[c].encoding = encoding;
    image[c].step = static_cast<std::uint32_t>(pictures[c].cols * pictures[c].elemSize());
    image[c].data.assign(pictures[c].data, pictures[c].data + pictures[c].total() * pictures[c].elemSize());
    image[c].header.frame_id = "cam" + std::to_string(c);
  }
  sensor_msgs::Imu imu;
  imu.header.frame_id = "imu";
  imu.angular_velocity.z = 0.1;
  imu.linear_acceleration.z = 9.81;
  for (int i = 0; i < pairs; ++i) {
    const std::uint64_t t = 1'000'000'000'000ull + static_cast<std::uint64_t>(i) * 100'000'000ull;
    for (int k = 0; k < 20; ++k) {
      ros::Time stamp;
      stamp.fromNSec(t + static_cast<std::uint64_t>(k) * 5'000'000ull);
      imu.header.stamp = stamp;
      bag.write("/imu", stamp, imu);
    }
    for (int c = 0; c < 2; ++c) {
      ros::Time stamp;
      stamp.fromNSec(t + static_cast<std::uint64_t>(c) * 1000);
      image[c].header.stamp = stamp;
      bag.write(c == 0 ? "/cam0/image_raw" : "/cam1/image_raw", stamp, image[c]);
    }
  }
  bag.close();
}

}  // namespace flue::bench
