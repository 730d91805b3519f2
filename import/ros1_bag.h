#pragma once

// ROS 1 bags, format 2.0 (wiki.ros.org/Bags/Format/2.0), in recording.h's terms.
// An indexed bag is read with Debian's rosbag_storage (rosbag::Bag, rosbag::View,
// in time order; uncompressed, bz2 and lz4 chunks). A bag without its index (the
// recorder lost power before it wrote it: index_pos 0 or past the end) or one
// that rosbag refuses is read sequentially here, record after record, the
// chunks decompressed by rosbag_storage: every complete message before a cut is
// kept and the cut is reported with its byte offset. Payloads stay serialised
// (message encoding "ros1"); ros1_messages.h decodes them. One channel per
// (topic, type), however many connections published it.

#include <string>

#include "import/recording.h"

namespace flue::import {

// True when `path` starts with "#ROSBAG V2.0\n". flue::IoError when unreadable.
bool IsRos1Bag(const std::string& path);

RecordingReport ReadRos1Bag(const std::string& path, const RecordingReadOptions& options,
                            const RecordingCallback& on_message);

}  // namespace flue::import
