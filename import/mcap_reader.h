#pragma once

// A front-to-back reader of MCAP files (github.com/foxglove/mcap,
// website/docs/spec), hand-written because Debian 12 packages no MCAP library.
// One pass, bounded memory: one record (a chunk) and its decompressed data are
// held at a time. Reads Header, Schema, Channel, Message, Chunk ("", zstd, lz4)
// and Data End; skips Message Index, Attachment, Metadata and private records;
// stops at Data End (the summary section is read by ReadMcapSummary). Problems
// are collected, never thrown, so that a file cut off by a power loss yields every
// complete message before the cut.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>

#include "io/problem.h"
#include "io/progress.h"

namespace flue::import {

struct McapChannel {
  std::uint16_t id = 0;
  std::string topic;
  std::string message_encoding;  // "cdr" for ROS 2
  std::string schema_name;       // "sensor_msgs/msg/Image"; empty without a schema
  std::string schema_encoding;   // "ros2msg", "ros2idl", ...
};

struct McapMessage {
  const McapChannel* channel = nullptr;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::uint64_t index = 0;  // this message's number on its channel, from 0
  // Where the record is: its byte offset in the file, or, inside a chunk, the
  // chunk record's file offset and the record's offset in the chunk's data.
  std::optional<std::uint64_t> chunk_offset;
  std::uint64_t offset = 0;
  std::span<const std::uint8_t> data;  // valid during the callback only

  // "FILE: /topic message 12 (chunk at byte 4096, record at byte 80 of its data)".
  std::string Place(const std::string& file) const;
};

struct McapReadOptions {
  bool check_crc = true;      // chunks' uncompressed_crc and Data End's data_section_crc
  ProgressCallback progress;  // stage "reading", in KiB of the file
};

struct McapReadReport {
  std::uint64_t file_bytes = 0;
  std::uint64_t bytes_read = 0;  // up to the end of the last record read
  std::string library;           // the Header's writer
  std::string profile;           // the Header's profile ("ros2")
  std::size_t chunks = 0;
  std::size_t chunks_skipped = 0;       // bad CRC, unknown compression, corrupt
  std::size_t messages = 0;             // delivered to the callback
  bool data_end = false;                // a Data End or Footer record was reached
  std::optional<std::uint64_t> cut_at;  // where the file ends in the middle of a record
  std::map<std::uint16_t, McapChannel> channels;
  io::Problems problems;  // each names the file and a byte offset
};

using McapMessageCallback = std::function<void(const McapMessage&)>;

// Reads `path` front to back. Throws flue::InputError when it is not an MCAP file
// (magic, Header), flue::IoError when it cannot be read, flue::Cancelled from
// progress; everything else is reported.
McapReadReport ReadMcap(const std::string& path, const McapReadOptions& options,
                        const McapMessageCallback& on_message);

namespace mcap {
class Cursor;
// Schema id -> (name, encoding), as the Schema records (op 0x03) give them.
using SchemaNames = std::map<std::uint16_t, std::pair<std::string, std::string>>;
// A Schema record's id, name and encoding into `schemas` (the data is not kept).
void ReadSchema(Cursor& record, SchemaNames& schemas);
// A Channel record (op 0x04) with its schema's name and encoding.
McapChannel ReadChannel(Cursor& record, const SchemaNames& schemas);
}  // namespace mcap

}  // namespace flue::import
