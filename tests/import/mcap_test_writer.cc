#include "tests/import/mcap_test_writer.h"

#include <cstring>
#include <stdexcept>

#include <lz4frame.h>
#include <zstd.h>

namespace flue::import::testing {

namespace {

// Little-endian field appenders (spec "Serialization").
void Put(Bytes& b, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void P16(Bytes& b, std::uint64_t v) { Put(b, v, 2); }
void P32(Bytes& b, std::uint64_t v) { Put(b, v, 4); }
void P64(Bytes& b, std::uint64_t v) { Put(b, v, 8); }
void PStr(Bytes& b, const std::string& s) {
  P32(b, s.size());
  b.insert(b.end(), s.begin(), s.end());
}
void PBytes(Bytes& b, const Bytes& s) { b.insert(b.end(), s.begin(), s.end()); }

const std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

Bytes Compress(Compression c, const Bytes& in) {
  if (c == Compression::kNone) return in;
  Bytes out;
  if (c == Compression::kZstd) {
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 1);
    if (ZSTD_isError(n)) throw std::runtime_error("zstd");
    out.resize(n);
  } else {
    out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n)) throw std::runtime_error("lz4");
    out.resize(n);
  }
  return out;
}

std::string CompressionName(Compression c) {
  return c == Compression::kZstd ? "zstd" : c == Compression::kLz4 ? "lz4" : "";
}

}  // namespace

std::uint32_t TestCrc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc) {
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

McapTestWriter::McapTestWriter(const std::string& path, const McapWriterOptions& options)
    : options_(options), out_(path, std::ios::binary) {
  if (!out_) throw std::runtime_error("cannot write " + path);
  Write(Bytes(kMagic, kMagic + 8));
  Bytes header;
  PStr(header, "ros2");
  PStr(header, "flue test writer");
  Emit(0x01, header);
}

void McapTestWriter::Write(const Bytes& bytes) {
  out_.write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  if (options_.crc) crc_ = TestCrc32(bytes.data(), bytes.size(), crc_);
  offset_ += bytes.size();
}

void McapTestWriter::Record(std::uint8_t op, const Bytes& content, Bytes& to) {
  to.push_back(op);
  P64(to, content.size());
  PBytes(to, content);
}

void McapTestWriter::Emit(std::uint8_t op, const Bytes& content) {
  Bytes r;
  Record(op, content, r);
  Write(r);
}

std::uint16_t McapTestWriter::AddChannel(const std::string& topic, const std::string& schema_name) {
  const std::uint16_t id = next_id_++;
  Bytes schema, channel;
  P16(schema, id);
  PStr(schema, schema_name);
  PStr(schema, "ros2msg");
  PStr(schema, "# definition not needed by flue");
  P16(channel, id);
  P16(channel, id);  // schema id = channel id
  PStr(channel, topic);
  PStr(channel, "cdr");
  Bytes metadata;
  PStr(metadata, "offered_qos_profiles");
  PStr(metadata, "");
  P32(channel, metadata.size());
  PBytes(channel, metadata);
  Record(0x03, schema, schemas_);
  Record(0x04, channel, channels_);
  if (options_.chunked) {
    Record(0x03, schema, chunk_);
    Record(0x04, channel, chunk_);
  } else {
    Emit(0x03, schema);
    Emit(0x04, channel);
  }
  return id;
}

void McapTestWriter::AddMessage(std::uint16_t channel, std::uint64_t log_time_ns,
                                const Bytes& data) {
  Bytes m;
  P16(m, channel);
  P32(m, counts_[channel]);
  P64(m, log_time_ns);
  P64(m, log_time_ns);
  PBytes(m, data);
  ++counts_[channel];
  if (messages_++ == 0) first_ns_ = log_time_ns;
  first_ns_ = std::min(first_ns_, log_time_ns);
  last_ns_ = std::max(last_ns_, log_time_ns);
  if (!options_.chunked) {
    Emit(0x05, m);
    return;
  }
  if (chunk_index_.empty()) chunk_start_ = chunk_end_ = log_time_ns;
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  chunk_index_[channel].push_back({log_time_ns, chunk_.size()});
  Record(0x05, m, chunk_);
  if (chunk_.size() >= options_.chunk_bytes) CloseChunk();
}

void McapTestWriter::CloseChunk() {
  if (chunk_.empty()) return;
  const Bytes records = Compress(options_.compression, chunk_);
  Bytes c;
  P64(c, chunk_index_.empty() ? 0 : chunk_start_);
  P64(c, chunk_index_.empty() ? 0 : chunk_end_);
  P64(c, chunk_.size());
  P32(c, options_.crc ? TestCrc32(chunk_.data(), chunk_.size()) : 0);
  PStr(c, CompressionName(options_.compression));
  P64(c, records.size());
  WrittenChunk written{offset_, 9 + c.size() + records.size(), offset_ + 9 + c.size(), 0};
  PBytes(c, records);
  Emit(0x06, c);
  const std::uint64_t index_start = offset_;
  Bytes index_offsets;
  for (const auto& [channel, entries] : chunk_index_) {
    P16(index_offsets, channel);
    P64(index_offsets, offset_);
    Bytes mi;
    P16(mi, channel);
    P32(mi, entries.size() * 16);
    for (const auto& [t, o] : entries) {
      P64(mi, t);
      P64(mi, o);
    }
    Emit(0x07, mi);
    written.messages += entries.size();
  }
  Bytes ci;
  P64(ci, chunk_index_.empty() ? 0 : chunk_start_);
  P64(ci, chunk_index_.empty() ? 0 : chunk_end_);
  P64(ci, written.offset);
  P64(ci, written.length);
  P32(ci, index_offsets.size());
  PBytes(ci, index_offsets);
  P64(ci, offset_ - index_start);
  PStr(ci, CompressionName(options_.compression));
  P64(ci, records.size());
  P64(ci, chunk_.size());
  Record(0x08, ci, chunk_indexes_);
  chunks_.push_back(written);
  chunk_.clear();
  chunk_index_.clear();
}

void McapTestWriter::Finish() {
  CloseChunk();
  Bytes data_end;
  P32(data_end, options_.crc ? crc_ : 0);
  Emit(0x0F, data_end);
  std::uint64_t summary_start = 0, summary_offset_start = 0;
  crc_ = 0;  // from here: the summary CRC
  if (options_.summary) {
    summary_start = offset_;
    Bytes stats;
    P64(stats, messages_);
    P16(stats, next_id_ - 1);
    P32(stats, next_id_ - 1);
    P32(stats, 0);
    P32(stats, 0);
    P32(stats, chunks_.size());
    P64(stats, first_ns_);
    P64(stats, last_ns_);
    Bytes counts;
    for (const auto& [channel, n] : counts_) {
      P16(counts, channel);
      P64(counts, n);
    }
    P32(stats, counts.size());
    PBytes(stats, counts);
    Bytes statistics;
    Record(0x0B, stats, statistics);
    Bytes offsets;
    for (const auto& [op, group] : {std::pair<std::uint8_t, const Bytes*>{0x03, &schemas_},
                                    {0x04, &channels_},
                                    {0x0B, &statistics},
                                    {0x08, &chunk_indexes_}}) {
      if (group->empty()) continue;
      Bytes so;
      so.push_back(op);
      P64(so, offset_);
      P64(so, group->size());
      Record(0x0E, so, offsets);
      Write(*group);
    }
    summary_offset_start = offset_;
    Write(offsets);
  }
  Bytes footer = {0x02};
  P64(footer, 20);
  P64(footer, summary_start);
  P64(footer, summary_offset_start);
  const std::uint32_t summary_crc =
      options_.summary && options_.crc ? TestCrc32(footer.data(), footer.size(), crc_) : 0;
  P32(footer, summary_crc);
  Write(footer);
  Write(Bytes(kMagic, kMagic + 8));
  out_.close();
}

void WriteBytes(const std::string& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

Bytes ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace flue::import::testing
