#include "import/ros1_bag.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <vector>

#include <bzlib.h>
#include <roslz4/lz4s.h>
#include <rosbag/bag.h>
#include <rosbag/chunked_file.h>
#include <rosbag/view.h>

#include "io/error.h"

namespace flue::import {

namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicBytes = 13;
// Record headers are a few hundred bytes; chunks rosbag writes are 768 KiB by
// default (an image makes one bigger). Longer lengths are taken for damage.
constexpr std::uint32_t kMaxHeaderBytes = 1u << 20;
constexpr std::uint32_t kMaxDataBytes = 1u << 30;

// The record ops of format 2.0.
constexpr std::uint8_t kOpMessage = 0x02, kOpBagHeader = 0x03, kOpChunk = 0x05,
                       kOpChunkInfo = 0x06, kOpConnection = 0x07;

std::uint32_t U32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}

std::uint64_t U64(const std::uint8_t* p) { return U32(p) | std::uint64_t{U32(p + 4)} << 32; }

// A record header or connection header: fields of uint32 length + "name=value".
using Fields = std::map<std::string, std::string>;

bool ParseFields(const std::uint8_t* p, std::size_t n, Fields& out) {
  std::size_t at = 0;
  while (at < n) {
    if (n - at < 4) return false;
    const std::uint32_t len = U32(p + at);
    at += 4;
    if (len > n - at) return false;
    const char* field = reinterpret_cast<const char*>(p + at);
    const void* eq = std::memchr(field, '=', len);
    if (!eq) return false;
    const std::size_t name_len = static_cast<const char*>(eq) - field;
    out[std::string(field, name_len)] = std::string(field + name_len + 1, len - name_len - 1);
    at += len;
  }
  return true;
}

bool FieldU32(const Fields& f, const char* name, std::uint32_t& v) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != 4) return false;
  v = U32(reinterpret_cast<const std::uint8_t*>(it->second.data()));
  return true;
}

bool FieldU64(const Fields& f, const char* name, std::uint64_t& v) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != 8) return false;
  v = U64(reinterpret_cast<const std::uint8_t*>(it->second.data()));
  return true;
}

// ROS 1 time: uint32 sec, uint32 nsec.
bool FieldTime(const Fields& f, const char* name, std::uint64_t& ns) {
  std::uint64_t raw = 0;
  if (!FieldU64(f, name, raw)) return false;
  ns = (raw & 0xffffffffu) * 1'000'000'000ull + (raw >> 32);
  return true;
}

// As much of a chunk cut short as decompresses: bz2 and ROS's lz4 framing both
// stream, so the bytes before the cut give the records before it. Returns the
// bytes produced into `out` (sized to the chunk's uncompressed size).
std::size_t InflatePrefix(const std::string& compression, std::vector<std::uint8_t>& in,
                          std::vector<std::uint8_t>& out) {
  if (compression == "bz2") {
    bz_stream z{};
    if (BZ2_bzDecompressInit(&z, 0, 0) != BZ_OK) return 0;
    z.next_in = reinterpret_cast<char*>(in.data());
    z.avail_in = static_cast<unsigned>(in.size());
    z.next_out = reinterpret_cast<char*>(out.data());
    z.avail_out = static_cast<unsigned>(out.size());
    while (z.avail_in > 0 && z.avail_out > 0 && BZ2_bzDecompress(&z) == BZ_OK) {
    }
    const std::size_t produced = out.size() - z.avail_out;
    BZ2_bzDecompressEnd(&z);
    return produced;
  }
  if (compression == "lz4") {
    roslz4_stream z{};
    if (roslz4_decompressStart(&z) != ROSLZ4_OK) return 0;
    z.input_next = reinterpret_cast<char*>(in.data());
    z.input_left = static_cast<int>(in.size());
    z.output_next = reinterpret_cast<char*>(out.data());
    z.output_left = static_cast<int>(out.size());
    roslz4_decompress(&z);  // stops with an error code where the input ends
    const std::size_t produced = out.size() - static_cast<std::size_t>(z.output_left);
    roslz4_decompressEnd(&z);
    return produced;
  }
  return 0;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// Channels by (topic, type), numbered in the order they appear.
class Channels {
 public:
  explicit Channels(RecordingReport& report) : report_(report) {}

  const RecordingChannel* Add(const std::string& topic, const std::string& type) {
    const auto key = std::make_pair(topic, type);
    if (const auto it = ids_.find(key); it != ids_.end()) return &report_.channels[it->second];
    const auto id = static_cast<std::uint32_t>(ids_.size());
    ids_[key] = id;
    RecordingChannel& c = report_.channels[id];
    c.id = id;
    c.topic = topic;
    c.schema_name = type;
    c.message_encoding = "ros1";
    c.schema_encoding = "ros1msg";
    return &c;
  }

  std::uint64_t NextIndex(const RecordingChannel* c) { return counts_[c->id]++; }

 private:
  RecordingReport& report_;
  std::map<std::pair<std::string, std::string>, std::uint32_t> ids_;
  std::map<std::uint32_t, std::uint64_t> counts_;
};

// The bag header record at byte 13: index_pos, conn_count, chunk_count.
struct BagHeader {
  bool ok = false;
  std::string encryptor;  // rosbag's encryption plugin, when the bag is encrypted
  std::uint64_t index_pos = 0;
  std::uint32_t connections = 0, chunks = 0;
  std::uint64_t end = 0;  // the byte after the record
};

class SequentialReader {
 public:
  SequentialReader(const std::string& path, const RecordingReadOptions& options,
                   const RecordingCallback& on_message, RecordingReport& report)
      : path_(path),
        options_(options),
        on_message_(on_message),
        report_(report),
        channels_(report) {}

  // Reads every record from byte 13 on.
  void Run() {
    file_.reset(std::fopen(path_.c_str(), "rb"));
    if (!file_) throw IoError(path_ + ": cannot open: " + std::strerror(errno));
    std::setvbuf(file_.get(), nullptr, _IOFBF, 1 << 20);
    std::fseek(file_.get(), static_cast<long>(kMagicBytes), SEEK_SET);
    pos_ = kMagicBytes;
    while (Record()) {
    }
    report_.bytes_read = pos_;
  }

 private:
  std::size_t Read(std::uint8_t* out, std::size_t n) {
    const std::size_t got = std::fread(out, 1, n, file_.get());
    if (got < n && std::ferror(file_.get()))
      throw IoError(path_ + ": read failed: " + std::strerror(errno));
    pos_ += got;
    return got;
  }

  std::string At(std::uint64_t offset) const { return path_ + ": byte " + std::to_string(offset); }

  void Cut(std::uint64_t record_at, const std::string& what) {
    report_.cut_at = report_.file_bytes;
    report_.problems.Error(At(record_at),
                           "the bag ends at byte " + std::to_string(report_.file_bytes) +
                               " in the middle of " + what + " (cut off: the recorder lost "
                               "power or the copy is incomplete); the " +
                               std::to_string(report_.messages) +
                               " complete messages before it are kept");
  }

  // One top-level record; false at the end of the file or where reading must stop.
  bool Record() {
    const std::uint64_t at = pos_;
    std::uint8_t len[4];
    const std::size_t got = Read(len, 4);
    if (got == 0) return false;  // the end
    if (got < 4) return Cut(at, "a record's header length"), false;
    const std::uint32_t header_len = U32(len);
    if (header_len > kMaxHeaderBytes) {
      report_.problems.Error(At(at), "record header of " + std::to_string(header_len) +
                                         " bytes: not a record (the bag is corrupt from here)");
      return false;
    }
    header_.resize(header_len);
    if (Read(header_.data(), header_len) < header_len) return Cut(at, "a record header"), false;
    if (Read(len, 4) < 4) return Cut(at, "a record's data length"), false;
    const std::uint32_t data_len = U32(len);
    Fields fields;
    const bool parsed = ParseFields(header_.data(), header_.size(), fields);
    const auto op = fields.find("op");
    if (!parsed || op == fields.end() || op->second.size() != 1) {
      report_.problems.Error(At(at), "record without a readable op field: the bag is corrupt "
                                     "from here");
      return false;
    }
    const auto code = static_cast<std::uint8_t>(op->second[0]);
    if (data_len > kMaxDataBytes) {
      report_.problems.Error(At(at), "record of " + std::to_string(data_len) +
                                         " bytes: corrupt from here");
      return false;
    }
    if (code == kOpChunkInfo) return ChunkInfo(at, fields, data_len);
    if (code != kOpChunk && code != kOpConnection && code != kOpMessage) {
      // Bag header, index data: not needed for a front-to-back read.
      if (report_.file_bytes - pos_ < data_len) return Cut(at, "a record"), false;
      std::fseek(file_.get(), static_cast<long>(data_len), SEEK_CUR);
      pos_ += data_len;
      return true;
    }
    data_.resize(data_len);
    if (const std::size_t got = Read(data_.data(), data_len); got < data_len) {
      if (code != kOpChunk) return Cut(at, "a record"), false;
      // A chunk cut short still holds whole records before the cut (compressed
      // ones as far as their bytes decompress).
      data_.resize(got);
      const std::size_t before = report_.messages;
      const std::string compression =
          fields.count("compression") ? fields.at("compression") : std::string("?");
      Chunk(at, fields, true);
      Cut(at, "a chunk (" + compression + "; " + std::to_string(report_.messages - before) +
                  " of its messages lie wholly before the cut and are kept)");
      return false;
    }
    if (code == kOpChunk) return Chunk(at, fields, false), true;
    Inner(at, std::nullopt, 0, code, fields, data_.data(), data_.size());
    ReportProgress(options_.progress, {"reading", static_cast<std::size_t>(pos_ >> 10),
                                       static_cast<std::size_t>(report_.file_bytes >> 10)});
    return true;
  }

  // The index's chunk info (op 0x06): per connection, how many messages the
  // chunk holds. Summed, they say how many messages the whole bag should give.
  bool ChunkInfo(std::uint64_t at, const Fields& fields, std::uint32_t data_len) {
    data_.resize(data_len);
    if (Read(data_.data(), data_len) < data_len) return Cut(at, "the index"), false;
    std::uint32_t connections = 0;
    if (!FieldU32(fields, "count", connections) ||
        std::uint64_t{connections} * 8 > data_.size()) {
      report_.problems.Warning(At(at), "chunk info record without a usable count; the index "
                                       "is not used");
      return true;
    }
    report_.indexed = true;
    std::uint64_t sum = report_.indexed_messages.value_or(0);
    for (std::uint32_t i = 0; i < connections; ++i) sum += U32(data_.data() + 8 * i + 4);
    report_.indexed_messages = sum;
    return true;
  }

  // `partial`: the file ends inside this (uncompressed) chunk; the records
  // wholly inside what was read are delivered, the last, cut one is not.
  void Chunk(std::uint64_t at, const Fields& fields, bool partial) {
    ++report_.chunks;
    const auto compression = fields.find("compression");
    std::uint32_t size = 0;
    if (compression == fields.end() || !FieldU32(fields, "size", size)) {
      ++report_.chunks_skipped;
      report_.problems.Error(At(at), "chunk without compression or size; skipped");
      return;
    }
    const std::uint8_t* chunk = data_.data();
    std::size_t chunk_len = data_.size();
    if (compression->second != "none") {
      rosbag::CompressionType type;
      if (compression->second == "bz2")
        type = rosbag::compression::BZ2;
      else if (compression->second == "lz4")
        type = rosbag::compression::LZ4;
      else {
        ++report_.chunks_skipped;
        report_.problems.Error(At(at), "chunk compressed with '" + compression->second +
                                           "' (flue reads none, bz2, lz4); skipped");
        return;
      }
      if (size > kMaxDataBytes) {
        ++report_.chunks_skipped;
        report_.problems.Error(At(at), "chunk of " + std::to_string(size) +
                                           " bytes uncompressed: corrupt; skipped");
        return;
      }
      inflated_.resize(size);
      if (partial) {
        chunk = inflated_.data();
        chunk_len = InflatePrefix(compression->second, data_, inflated_);
      } else {
        try {
          decompressor_.decompress(type, inflated_.data(), size, data_.data(),
                                   static_cast<unsigned>(data_.size()));
        } catch (const rosbag::BagException& e) {
          ++report_.chunks_skipped;
          report_.problems.Error(At(at), std::string("chunk does not decompress (") + e.what() +
                                             "); its messages are skipped");
          return;
        }
        chunk = inflated_.data();
        chunk_len = size;
      }
    }
    std::size_t offset = 0;
    while (offset < chunk_len) {
      const std::size_t record = offset;
      Fields inner;
      std::uint32_t data_len = 0;
      if (chunk_len - offset < 4) break;
      const std::uint32_t header_len = U32(chunk + offset);
      offset += 4;
      if (partial && header_len > chunk_len - offset) break;
      if (header_len > chunk_len - offset || !ParseFields(chunk + offset, header_len, inner)) {
        report_.problems.Error(At(at), "chunk's record at byte " + std::to_string(record) +
                                           " of its data is corrupt; the rest of the chunk "
                                           "is skipped");
        return;
      }
      offset += header_len;
      if (chunk_len - offset < 4) break;
      data_len = U32(chunk + offset);
      offset += 4;
      if (partial && data_len > chunk_len - offset) break;
      if (data_len > chunk_len - offset) {
        report_.problems.Error(At(at), "chunk's record at byte " + std::to_string(record) +
                                           " of its data runs past the chunk; skipped");
        return;
      }
      const auto op = inner.find("op");
      if (op != inner.end() && op->second.size() == 1)
        Inner(at, record, record, static_cast<std::uint8_t>(op->second[0]), inner,
              chunk + offset, data_len);
      offset += data_len;
    }
    ReportProgress(options_.progress, {"reading", static_cast<std::size_t>(pos_ >> 10),
                                       static_cast<std::size_t>(report_.file_bytes >> 10)});
  }

  // A connection or message record, at top level or inside the chunk at `chunk_at`.
  void Inner(std::uint64_t at, std::optional<std::uint64_t> chunk_at, std::uint64_t offset,
             std::uint8_t op, const Fields& fields, const std::uint8_t* data, std::size_t len) {
    const std::string place = chunk_at ? At(at) + " (chunk), record at byte " +
                                             std::to_string(offset) + " of its data"
                                       : At(at);
    if (op == kOpConnection) {
      std::uint32_t conn = 0;
      Fields connection;
      if (!FieldU32(fields, "conn", conn) || !ParseFields(data, len, connection) ||
          !connection.count("type")) {
        report_.problems.Error(place, "connection record without conn or type; skipped");
        return;
      }
      const auto topic = fields.find("topic");
      connections_[conn] =
          channels_.Add(topic != fields.end() ? topic->second : connection["topic"],
                        connection["type"]);
      return;
    }
    if (op != kOpMessage) return;  // index data inside a chunk: not written by rosbag
    RecordedMessage m;
    std::uint32_t conn = 0;
    if (!FieldU32(fields, "conn", conn) || !FieldTime(fields, "time", m.log_time_ns)) {
      report_.problems.Error(place, "message record without conn or time; skipped");
      return;
    }
    const auto it = connections_.find(conn);
    if (it == connections_.end()) {
      report_.problems.Error(place, "message on connection " + std::to_string(conn) +
                                        ", which no connection record defined before it; "
                                        "skipped");
      return;
    }
    m.channel = it->second;
    m.publish_time_ns = m.log_time_ns;
    m.index = channels_.NextIndex(m.channel);
    m.where = chunk_at ? RecordedMessage::Where::kChunk : RecordedMessage::Where::kFileOffset;
    m.chunk_offset = chunk_at ? std::optional<std::uint64_t>(at) : std::nullopt;
    m.offset = chunk_at ? offset : at;
    m.data = {data, len};
    ++report_.messages;
    on_message_(m);
  }

  std::string path_;
  const RecordingReadOptions& options_;
  const RecordingCallback& on_message_;
  RecordingReport& report_;
  Channels channels_;
  std::unique_ptr<std::FILE, FileCloser> file_;
  std::uint64_t pos_ = 0;
  std::vector<std::uint8_t> header_, data_, inflated_;
  std::map<std::uint32_t, const RecordingChannel*> connections_;
  rosbag::ChunkedFile decompressor_;
};

BagHeader ReadBagHeader(std::FILE* f, std::uint64_t file_bytes) {
  BagHeader h;
  std::uint8_t len[4];
  std::fseek(f, static_cast<long>(kMagicBytes), SEEK_SET);
  if (std::fread(len, 1, 4, f) != 4) return h;
  const std::uint32_t header_len = U32(len);
  if (header_len > 4096) return h;
  std::vector<std::uint8_t> header(header_len);
  if (std::fread(header.data(), 1, header_len, f) != header_len) return h;
  if (std::fread(len, 1, 4, f) != 4) return h;
  Fields fields;
  if (!ParseFields(header.data(), header.size(), fields)) return h;
  const auto op = fields.find("op");
  if (op == fields.end() || op->second != std::string(1, static_cast<char>(kOpBagHeader)))
    return h;
  if (const auto e = fields.find("encryptor"); e != fields.end()) h.encryptor = e->second;
  h.ok = FieldU64(fields, "index_pos", h.index_pos) &&
         FieldU32(fields, "conn_count", h.connections) &&
         FieldU32(fields, "chunk_count", h.chunks);
  h.end = kMagicBytes + 8 + header_len + U32(len);
  h.ok = h.ok && h.end <= file_bytes;
  return h;
}

// The indexed path: rosbag::Bag and rosbag::View, messages in time order.
void ReadIndexed(const std::string& path, const RecordingReadOptions& options,
                 const RecordingCallback& on_message, RecordingReport& report) {
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  const std::size_t total = view.size();
  report.indexed = true;
  report.indexed_messages = total;
  Channels channels(report);
  std::vector<std::uint8_t> buffer;
  for (const rosbag::ConnectionInfo* c : view.getConnections())
    channels.Add(c->topic, c->datatype);
  std::size_t done = 0;
  for (const rosbag::MessageInstance& instance : view) {
    RecordedMessage m;
    m.channel = channels.Add(instance.getTopic(), instance.getDataType());
    const ros::Time& t = instance.getTime();
    m.log_time_ns = std::uint64_t{t.sec} * 1'000'000'000ull + t.nsec;
    m.publish_time_ns = m.log_time_ns;
    m.index = channels.NextIndex(m.channel);
    m.where = RecordedMessage::Where::kNone;
    buffer.resize(instance.size());
    ros::serialization::OStream stream(buffer.data(), static_cast<std::uint32_t>(buffer.size()));
    instance.write(stream);
    m.data = {buffer.data(), buffer.size()};
    ++report.messages;
    on_message(m);
    if (++done % 64 == 0 || done == total)
      ReportProgress(options.progress, {"reading", done, total});
  }
  report.bytes_read = report.file_bytes;
}

}  // namespace

bool IsRos1Bag(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw IoError(path + ": cannot open: " + std::strerror(errno));
  char magic[kMagicBytes] = {};
  return std::fread(magic, 1, kMagicBytes, f.get()) == kMagicBytes &&
         std::memcmp(magic, kMagic, kMagicBytes) == 0;
}

RecordingReport ReadRos1Bag(const std::string& path, const RecordingReadOptions& options,
                            const RecordingCallback& on_message) {
  RecordingReport report;
  report.format = "ROS 1 bag 2.0";
  report.profile = "ros1";
  BagHeader header;
  {
    std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
    if (!f) throw IoError(path + ": cannot open: " + std::strerror(errno));
    char magic[kMagicBytes] = {};
    if (std::fread(magic, 1, kMagicBytes, f.get()) != kMagicBytes ||
        std::memcmp(magic, kMagic, kMagicBytes) != 0)
      throw InputError(path + ": not a ROS 1 bag of format 2.0 (it does not start with '" +
                       std::string(kMagic, kMagicBytes - 1) + "')");
    std::fseek(f.get(), 0, SEEK_END);
    report.file_bytes = static_cast<std::uint64_t>(std::ftell(f.get()));
    header = ReadBagHeader(f.get(), report.file_bytes);
  }
  if (!header.ok) {
    report.problems.Error(path + ": byte 13",
                          "the bag header record is unreadable; the bag is read record by record");
  } else if (!header.encryptor.empty()) {
    // Encrypted chunks: only rosbag's plugin (and the user's key) decrypts them.
    report.chunks = header.chunks;
    try {
      ReadIndexed(path, options, on_message, report);
    } catch (const rosbag::BagException& e) {
      throw InputError(path + ": the bag is encrypted (" + header.encryptor +
                       ") and rosbag cannot read it: " + e.what());
    }
    return report;
  } else if (header.index_pos == 0 || header.index_pos >= report.file_bytes) {
    report.problems.Warning(
        path, header.index_pos == 0
                  ? "the bag has no index (index_pos 0: the recorder did not close it); read "
                    "record by record"
                  : "the bag's index at byte " + std::to_string(header.index_pos) +
                        " lies past its end (" + std::to_string(report.file_bytes) +
                        " bytes: cut off); read record by record");
  }
  SequentialReader(path, options, on_message, report).Run();
  if (report.indexed_messages && *report.indexed_messages != report.messages)
    report.problems.Warning(path, "the index counts " + std::to_string(*report.indexed_messages) +
                                      " messages, " + std::to_string(report.messages) +
                                      " were read");
  return report;
}

}  // namespace flue::import
