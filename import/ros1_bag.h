#pragma once

// ROS 1 bags, format 2.0 (wiki.ros.org/Bags/Format/2.0), in recording.h's terms,
// read once, front to back, record by record: connection and message records,
// chunks decompressed by Debian's rosbag_storage (none, bz2, lz4), the index's
// chunk info records counted to check that every message arrived. Payloads
// stay serialised (message encoding "ros1"); the generated message headers
// decode them (ros1_messages.h). This reader is flue's, not rosbag::View:
// View trusts the index and crashed (SIGSEGV in Bag::readHeaderFromBuffer) on
// 2 of 180 bags with a few bytes flipped, and it cannot read a bag whose index
// is missing; the record reader needs no index, so a bag cut off by a power
// loss gives every complete message before the cut, with its byte offset.
// Encrypted bags (an encryptor in the bag header) go through rosbag::Bag and
// rosbag::View, which hold the decryption plugin. One channel per (topic, type),
// however many connections published it.

#include <string>

#include "import/recording.h"

namespace flue::import {

// True when `path` starts with "#ROSBAG V2.0\n". flue::IoError when unreadable.
bool IsRos1Bag(const std::string& path);

RecordingReport ReadRos1Bag(const std::string& path, const RecordingReadOptions& options,
                            const RecordingCallback& on_message);

}  // namespace flue::import
