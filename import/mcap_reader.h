#pragma once

// A front-to-back reader of MCAP files (recording.h's interface) (github.com/foxglove/mcap,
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

#include "import/recording.h"

namespace flue::import {

using McapChannel = RecordingChannel;
using McapMessage = RecordedMessage;
using McapReadOptions = RecordingReadOptions;
using McapReadReport = RecordingReport;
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
