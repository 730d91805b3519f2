#pragma once

// The import bench's recording as a ROS 1 bag, written by rosbag_storage (C++17
// unit, like the ROS 1 message headers). Keep this header C++17.

#include <string>

#include <opencv2/core/mat.hpp>

namespace flue::bench {

// `pairs` stereo pairs at 10 Hz of the two pictures (sensor_msgs/Image of
// `encoding`) and 20 IMU messages per pair; compression "none", "bz2", "lz4".
void WriteBenchBag(const std::string& path, int pairs, const cv::Mat pictures[2],
                   const std::string& encoding, const std::string& compression);

}  // namespace flue::bench
