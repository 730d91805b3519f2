#pragma once

// The optional summary section of an MCAP file (spec "Summary Section"), found
// through the Footer at the end of the file: the channels and the Statistics
// record, so that a listing and a progress bar know the counts before the pass.

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "import/mcap_reader.h"

namespace flue::import {

struct McapSummary {
  std::map<std::uint16_t, McapChannel> channels;
  bool has_statistics = false;
  std::uint64_t message_count = 0;  // from Statistics
  std::uint64_t start_ns = 0, end_ns = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
  std::size_t chunk_indexes = 0;
  std::string problem;  // a bad summary CRC or a malformed record; empty when fine
};

// nullopt when the file has no Footer at its end (cut off) or the Footer points
// at no summary section. flue::IoError when the file cannot be read.
std::optional<McapSummary> ReadMcapSummary(const std::string& path);

}  // namespace flue::import
