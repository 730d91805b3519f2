#include "import/mcap_summary.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

#include <zlib.h>

#include "import/mcap_bytes.h"
#include "io/error.h"

namespace flue::import {

namespace {

using mcap::Cursor;

constexpr std::size_t kFooterRecord = 1 + 8 + 8 + 8 + 4;  // opcode, length, fields

void ReadRecords(std::span<const std::uint8_t> bytes, McapSummary& summary) {
  mcap::SchemaNames schemas;
  Cursor all(bytes);
  while (all.left() > 0) {
    const std::uint8_t op = all.U8("opcode");
    Cursor c(all.Take(all.U64("record length"), "record"));
    if (op == mcap::kSchema) {
      mcap::ReadSchema(c, schemas);
    } else if (op == mcap::kChannel) {
      McapChannel ch = mcap::ReadChannel(c, schemas);
      summary.channels[ch.id] = std::move(ch);
    } else if (op == mcap::kStatistics) {
      summary.has_statistics = true;
      summary.message_count = c.U64("message_count");
      c.U16("schema_count");
      for (const char* f : {"channel_count", "attachment_count", "metadata_count", "chunk_count"})
        c.U32(f);
      summary.start_ns = c.U64("message_start_time");
      summary.end_ns = c.U64("message_end_time");
      Cursor counts(c.Take(c.U32("channel_message_counts"), "channel_message_counts"));
      while (counts.left() > 0) {
        const std::uint16_t id = counts.U16("channel id");
        summary.channel_message_counts[id] = counts.U64("count");
      }
    } else if (op == mcap::kChunkIndex) {
      ++summary.chunk_indexes;
    }
  }
}

}  // namespace

std::optional<McapSummary> ReadMcapSummary(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open: " + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  if (size < 8 + kFooterRecord + 8) return std::nullopt;
  const std::uint64_t footer_at = size - 8 - kFooterRecord;
  std::uint8_t tail[kFooterRecord + 8];
  in.seekg(static_cast<std::streamoff>(footer_at));
  if (!in.read(reinterpret_cast<char*>(tail), sizeof(tail))) return std::nullopt;
  if (tail[0] != mcap::kFooter || std::memcmp(tail + kFooterRecord, mcap::kMagic, 8) != 0)
    return std::nullopt;
  Cursor footer(std::span<const std::uint8_t>(tail + 9, kFooterRecord - 9));
  const std::uint64_t start = footer.U64("summary_start");
  const std::uint64_t offsets_start = footer.U64("summary_offset_start");
  const std::uint32_t crc = footer.U32("summary_crc");
  if (start == 0 || start >= footer_at) return std::nullopt;
  std::vector<std::uint8_t> bytes(footer_at - start);
  in.seekg(static_cast<std::streamoff>(start));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size())))
    throw IoError(path + ": cannot read the summary section");
  McapSummary summary;
  if (crc != 0) {
    uLong actual = crc32(0, bytes.data(), static_cast<uInt>(bytes.size()));
    actual = crc32(actual, tail, 9 + 16);  // the Footer up to summary_offset_start
    if (actual != crc)
      summary.problem = path + ": byte " + std::to_string(start) +
                        ": the summary section's CRC32 does not match the Footer's; not used";
  }
  const std::uint64_t end =
      offsets_start > start && offsets_start < footer_at ? offsets_start : footer_at;
  try {
    if (summary.problem.empty())
      ReadRecords(std::span<const std::uint8_t>(bytes.data(), end - start), summary);
  } catch (const mcap::Malformed& e) {
    summary = McapSummary{};
    summary.problem = path + ": byte " + std::to_string(start) + ": malformed summary section (" +
                      e.what() + "); not used";
  }
  return summary;
}

}  // namespace flue::import
