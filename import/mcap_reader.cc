#include "import/mcap_reader.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include <zlib.h>

#include "import/decompress.h"
#include "import/mcap_bytes.h"
#include "io/error.h"

namespace flue::import {

namespace {

using mcap::Cursor;
using mcap::Malformed;

// Chunks are typically 1-100 MB; a bigger length is taken for damage, not read.
constexpr std::uint64_t kMaxRecordBytes = std::uint64_t{1} << 30;

std::uint32_t Crc32(std::uint32_t crc, const std::uint8_t* data, std::size_t n) {
  while (n > 0) {  // zlib takes uInt lengths
    const auto step = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = static_cast<std::uint32_t>(crc32(crc, data, step));
    data += step;
    n -= step;
  }
  return crc;
}

class Reader {
 public:
  Reader(const std::string& path, const McapReadOptions& options,
         const McapMessageCallback& on_message)
      : path_(path), options_(options), on_message_(on_message) {}

  McapReadReport Run() {
    file_.reset(std::fopen(path_.c_str(), "rb"));
    if (!file_) throw IoError(path_ + ": cannot open: " + std::strerror(errno));
    std::setvbuf(file_.get(), nullptr, _IOFBF, 1 << 20);
    std::fseek(file_.get(), 0, SEEK_END);
    report_.file_bytes = static_cast<std::uint64_t>(std::ftell(file_.get()));
    std::fseek(file_.get(), 0, SEEK_SET);
    std::uint8_t magic[8] = {};
    if (Read(magic, 8) != 8 || std::memcmp(magic, mcap::kMagic, 8) != 0)
      throw InputError(path_ + ": not an MCAP file (it does not start with MCAP's magic bytes)");
    bool first = true;
    report_.format = "MCAP";
    while (ReadRecord(first)) first = false;
    return std::move(report_);
  }

 private:
  std::size_t Read(std::uint8_t* out, std::size_t n, bool crc = true) {
    const std::size_t got = std::fread(out, 1, n, file_.get());
    if (got < n && std::ferror(file_.get()))
      throw IoError(path_ + ": read failed: " + std::strerror(errno));
    if (crc && options_.check_crc) data_crc_ = Crc32(data_crc_, out, got);
    pos_ += got;
    return got;
  }

  // The data section's CRC over a record just read. An uncompressed chunk's
  // records are CRC'd once: their CRC is both the chunk's uncompressed_crc and,
  // combined (zlib's crc32_combine), part of the data section's.
  void RecordCrc(std::uint8_t op, bool whole) {
    records_crc_.reset();
    if (!options_.check_crc) return;
    const std::uint8_t* p = record_.data();
    const std::size_t n = record_.size();
    // Chunk: start, end (u64), uncompressed_size (u64), uncompressed_crc (u32),
    // compression (u32 length + bytes), records length (u64), records.
    constexpr std::size_t kFixed = 8 + 8 + 8 + 4;
    std::uint32_t name = 0;
    if (op == mcap::kChunk && whole && n >= kFixed + 4)
      std::memcpy(&name, p + kFixed, 4);
    const std::size_t prefix = kFixed + 4 + std::size_t{name} + 8;
    std::uint64_t records = 0;
    if (op == mcap::kChunk && whole && name == 0 && n >= prefix) {
      std::memcpy(&records, p + prefix - 8, 8);
      if (records <= n - prefix) {
        data_crc_ = Crc32(data_crc_, p, prefix);
        records_crc_ = Crc32(0, p + prefix, records);
        data_crc_ = static_cast<std::uint32_t>(
            crc32_combine(data_crc_, *records_crc_, static_cast<z_off_t>(records)));
        data_crc_ = Crc32(data_crc_, p + prefix + records, n - prefix - records);
        return;
      }
    }
    data_crc_ = Crc32(data_crc_, p, n);
  }

  std::string At(std::uint64_t offset) const { return path_ + ": byte " + std::to_string(offset); }

  void Cut(std::uint64_t record_at, const std::string& what) {
    report_.cut_at = pos_;
    report_.problems.Error(At(record_at), "the file ends at byte " + std::to_string(pos_) +
                                              " in the middle of " + what +
                                              " (cut off, e.g. by a power loss); everything "
                                              "before it is kept");
  }

  // One record of the file; false at the end of the data section.
  bool ReadRecord(bool first) {
    const std::uint64_t at = pos_;
    const std::uint32_t crc_before = data_crc_;
    std::uint8_t head[9];
    const std::size_t got = Read(head, 9);
    if (got == 0) {
      report_.cut_at = pos_;
      report_.problems.Error(At(at),
                             "the file ends without a Data End or Footer record "
                             "(cut off between records); everything before it is kept");
      return false;
    }
    if (got < 9) {
      Cut(at, "a record's opcode and length");
      return false;
    }
    const std::uint8_t op = head[0];
    std::uint64_t length;
    std::memcpy(&length, head + 1, 8);
    if (first && op != mcap::kHeader)
      throw InputError(At(at) + ": the first record is not an MCAP Header");
    if (length > kMaxRecordBytes) {  // memory stays bounded whatever the length field says
      report_.problems.Error(At(at), "record of " + std::to_string(length) + " bytes (opcode " +
                                         std::to_string(op) +
                                         ") is larger than flue reads (1 GiB): its length is "
                                         "probably damaged; reading stopped here");
      return false;
    }
    const std::uint64_t left = report_.file_bytes - pos_;
    const bool whole = length <= left;
    if (!whole && op != mcap::kChunk) {
      Cut(at,
          "a record of " + std::to_string(length) + " bytes (opcode " + std::to_string(op) + ")");
      return false;
    }
    record_.resize(whole ? length : left);
    if (Read(record_.data(), record_.size(), false) < record_.size()) {
      Cut(at, "a record");
      return false;
    }
    RecordCrc(op, whole);
    report_.bytes_read = pos_;
    try {
      return Dispatch(op, at, whole, crc_before);
    } catch (const Malformed& e) {
      if (!whole) {
        Cut(at, "a chunk's header");
        return false;
      }
      report_.problems.Error(At(at), std::string("malformed record (opcode ") + std::to_string(op) +
                                         "): " + e.what() + "; skipped");
      return true;
    }
  }

  bool Dispatch(std::uint8_t op, std::uint64_t at, bool whole, std::uint32_t crc_before) {
    Cursor c(record_);
    switch (op) {
      case mcap::kHeader:
        report_.profile = c.String("profile");
        report_.library = c.String("library");
        return true;
      case mcap::kChunk:
        Chunk(c, at, whole);
        Progress();
        return whole;
      case mcap::kDataEnd: {
        const std::uint32_t expected = c.U32("data_section_crc");
        if (options_.check_crc && expected != 0 && expected != crc_before)
          report_.problems.Error(At(at),
                                 "the data section's CRC32 does not match its Data End "
                                 "record: the file is damaged");
        report_.data_end = true;
        return false;
      }
      case mcap::kFooter:
        report_.data_end = true;
        return false;
      default:
        return Inner(op, c, std::nullopt, at);
    }
  }

  // Schema, Channel and Message records, in the data section or in a chunk.
  bool Inner(std::uint8_t op, Cursor& c, std::optional<std::uint64_t> chunk_at,
             std::uint64_t offset) {
    if (op == mcap::kSchema) {
      mcap::ReadSchema(c, schemas_);
    } else if (op == mcap::kChannel) {
      McapChannel channel = mcap::ReadChannel(c, schemas_);
      report_.channels[channel.id] = std::move(channel);
    } else if (op == mcap::kMessage) {
      Message(c, chunk_at, offset);
    }  // Message Index, Attachment, Metadata, private records: not needed
    return true;
  }

  void Message(Cursor& c, std::optional<std::uint64_t> chunk_at, std::uint64_t offset) {
    McapMessage m;
    const std::uint16_t channel_id = c.U16("channel_id");
    m.sequence = c.U32("sequence");
    m.log_time_ns = c.U64("log_time");
    m.publish_time_ns = c.U64("publish_time");
    m.data = c.Rest();
    m.chunk_offset = chunk_at;
    m.where = chunk_at ? McapMessage::Where::kChunk : McapMessage::Where::kFileOffset;
    m.offset = offset;
    auto it = report_.channels.find(channel_id);
    if (it == report_.channels.end()) {
      report_.problems.Error(m.Place(path_), "message on channel " + std::to_string(channel_id) +
                                                 ", which no Channel record defined; skipped");
      return;
    }
    m.channel = &it->second;
    m.index = counts_[channel_id]++;
    ++report_.messages;
    on_message_(m);
  }

  void Chunk(Cursor& c, std::uint64_t at, bool whole) {
    ++report_.chunks;
    c.U64("message_start_time");
    c.U64("message_end_time");
    const std::uint64_t size = c.U64("uncompressed_size");
    const std::uint32_t crc = c.U32("uncompressed_crc");
    const std::string compression = c.String("compression");
    const std::uint64_t records_size = c.U64("records length");
    std::span<const std::uint8_t> records =
        c.Take(std::min<std::uint64_t>(records_size, c.left()), "records");
    if (whole && records.size() < records_size) throw Malformed("records run past the chunk");
    // Uncompressed records are used where they lie in the record, not copied.
    const bool in_place = compression.empty() && whole && records.size() == size;
    const Decompressed d =
        in_place ? Decompressed{records.size(), ""} : Decompress(compression, records, size, chunk_data_);
    const std::string place =
        At(at) + " (chunk, " + (compression.empty() ? "uncompressed" : compression) + ")";
    if (whole && !d.error.empty()) {
      ++report_.chunks_skipped;
      report_.problems.Error(place, d.error + "; its messages are skipped");
      return;
    }
    const std::uint8_t* data = in_place ? records.data() : chunk_data_.data();
    if (whole && options_.check_crc && crc != 0) {
      const std::uint32_t actual =
          in_place && records_crc_ ? *records_crc_ : Crc32(0, data, d.size);
      if (actual != crc) {
        ++report_.chunks_skipped;
        report_.problems.Error(place, "CRC32 of the uncompressed data is " +
                                          std::to_string(actual) + ", the chunk says " +
                                          std::to_string(crc) +
                                          ": damaged; its messages are skipped");
        return;
      }
    }
    if (!whole)
      Cut(at, "a chunk (" + std::to_string(d.size) + " of its " + std::to_string(size) +
                  " bytes of records recovered, CRC not checked)");
    ChunkRecords(std::span<const std::uint8_t>(data, d.size), at, whole);
  }

  void ChunkRecords(std::span<const std::uint8_t> data, std::uint64_t at, bool whole) {
    std::size_t pos = 0;
    while (pos < data.size()) {
      if (data.size() - pos < 9 || [&] {
            std::uint64_t n;
            std::memcpy(&n, data.data() + pos + 1, 8);
            return n > data.size() - pos - 9;
          }()) {
        if (whole)
          report_.problems.Error(At(at), "chunk: truncated record at byte " + std::to_string(pos) +
                                             " of its data; the rest of the chunk is skipped");
        return;  // a cut chunk: its last record is incomplete, as reported
      }
      std::uint64_t n;
      std::memcpy(&n, data.data() + pos + 1, 8);
      Cursor c(data.subspan(pos + 9, n));
      try {
        Inner(data[pos], c, at, pos);
      } catch (const Malformed& e) {
        report_.problems.Error(At(at), "chunk: malformed record at byte " + std::to_string(pos) +
                                           " of its data: " + e.what() + "; skipped");
      }
      pos += 9 + n;
    }
  }

  void Progress() {
    ReportProgress(options_.progress, {"reading", static_cast<std::size_t>(pos_ >> 10),
                                       static_cast<std::size_t>(report_.file_bytes >> 10)});
  }

  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };

  const std::string& path_;
  const McapReadOptions& options_;
  const McapMessageCallback& on_message_;
  std::unique_ptr<std::FILE, FileCloser> file_;
  std::uint64_t pos_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<std::uint8_t> record_, chunk_data_;
  std::optional<std::uint32_t> records_crc_;  // RecordCrc's CRC of an uncompressed chunk's records
  mcap::SchemaNames schemas_;
  std::map<std::uint16_t, std::uint64_t> counts_;
  McapReadReport report_;
};

}  // namespace

McapReadReport ReadMcap(const std::string& path, const McapReadOptions& options,
                        const McapMessageCallback& on_message) {
  return Reader(path, options, on_message).Run();
}

namespace mcap {

void ReadSchema(Cursor& c, SchemaNames& schemas) {
  const std::uint16_t id = c.U16("schema id");
  std::string name = c.String("schema name");
  schemas[id] = {std::move(name), c.String("schema encoding")};
}

McapChannel ReadChannel(Cursor& c, const SchemaNames& schemas) {
  McapChannel channel;
  channel.id = c.U16("channel id");
  const std::uint16_t schema_id = c.U16("schema_id");
  channel.topic = c.String("topic");
  channel.message_encoding = c.String("message_encoding");
  if (auto it = schemas.find(schema_id); it != schemas.end())
    std::tie(channel.schema_name, channel.schema_encoding) = it->second;
  return channel;
}

}  // namespace mcap

}  // namespace flue::import
