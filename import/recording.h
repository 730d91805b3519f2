#pragma once

// One interface over the recordings flue imports, each read front to back by
// its own reader, payloads passed on undecoded (ros_messages.h decodes them):
//   MCAP (ROS 2's default storage)            mcap_reader.h, hand-written to the spec
//   ROS 1 bag, format 2.0                     ros1_bag.h, rosbag_storage
//   rosbag2 SQLite3 (.db3)                    rosbag2_sqlite.h, SQLite
//   a rosbag2 folder (metadata.yaml + files)  read file after file, as listed there
// The kind is found by content, never by the file's name. Problems are collected,
// never thrown, so that a recording cut off by a power loss yields every complete
// message before the cut.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>

#include "io/problem.h"
#include "io/progress.h"

namespace flue::import {

struct RecordingChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string message_encoding;  // "cdr" (ROS 2), "ros1"
  std::string schema_name;       // "sensor_msgs/msg/Image", "sensor_msgs/Image"; empty: none
  std::string schema_encoding;   // "ros2msg", "ros2idl", "ros1msg", ...
};

struct RecordedMessage {
  const RecordingChannel* channel = nullptr;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::uint64_t index = 0;  // this message's number on its channel, from 0
  // Where the record is: a byte offset in the file, or, inside a chunk, the
  // chunk record's file offset and the record's offset in the chunk's data; for
  // SQLite the row id of the messages table.
  enum class Where { kFileOffset, kChunk, kRow, kNone };
  Where where = Where::kFileOffset;
  std::optional<std::uint64_t> chunk_offset;
  std::uint64_t offset = 0;
  std::span<const std::uint8_t> data;  // valid during the callback only

  // "FILE: /topic message 12 (chunk at byte 4096, record at byte 80 of its data)".
  std::string Place(const std::string& file) const;
};

struct RecordingReadOptions {
  bool check_crc = true;      // MCAP chunks' uncompressed_crc and Data End's data_section_crc
  ProgressCallback progress;  // stage "reading", in KiB of the file
};

struct RecordingReport {
  std::string format;  // "MCAP", "ROS 1 bag 2.0", "rosbag2 SQLite3"
  std::uint64_t file_bytes = 0;
  std::uint64_t bytes_read = 0;  // up to the end of the last record read
  std::string library;           // the writer, where the file says
  std::string profile;           // "ros2", "ros1"
  std::size_t chunks = 0;
  std::size_t chunks_skipped = 0;       // bad CRC, unknown compression, corrupt
  std::size_t messages = 0;             // delivered to the callback
  bool data_end = false;                // MCAP: a Data End or Footer record was reached
  std::optional<std::uint64_t> cut_at;  // where the file ends in the middle of a record
  std::map<std::uint32_t, RecordingChannel> channels;
  // An index or summary that says what the recording holds (MCAP summary, the
  // bag's index, SQLite's table): the message count it gives, when it does.
  bool indexed = false;
  std::optional<std::uint64_t> indexed_messages;
  io::Problems problems;  // each names the file and a place in it
};

using RecordingCallback = std::function<void(const RecordedMessage&)>;

// Reads `path` (a file, or a rosbag2 folder) front to back. Throws
// flue::InputError when it is none of the kinds above, flue::IoError when it
// cannot be read, flue::Cancelled from progress; everything else is reported.
RecordingReport ReadRecording(const std::string& path, const RecordingReadOptions& options,
                              const RecordingCallback& on_message);

}  // namespace flue::import
