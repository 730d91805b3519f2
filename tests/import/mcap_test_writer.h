#pragma once

// Test-only MCAP and CDR writers, written from the MCAP specification and the
// XCDR1 rules independently of flue's reader (import/), so that the tests check
// the reader against the spec and not against itself: its own byte layout code,
// its own CRC (bitwise, not zlib's tables) and the compressors' one-shot APIs.

#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace flue::import::testing {

using Bytes = std::vector<std::uint8_t>;

enum class Compression { kNone, kZstd, kLz4 };

struct McapWriterOptions {
  bool chunked = true;
  Compression compression = Compression::kZstd;
  bool summary = true;                 // Schemas, Channels, Statistics, Chunk Indexes, offsets
  std::size_t chunk_bytes = 64 << 10;  // a chunk is closed once its records pass this
  bool crc = true;                     // write CRCs (else 0: "not available")
};

struct WrittenChunk {
  std::uint64_t offset = 0;          // of the Chunk record's opcode
  std::uint64_t length = 0;          // the whole record
  std::uint64_t records_offset = 0;  // of its (compressed) records field
  std::size_t messages = 0;
};

class McapTestWriter {
 public:
  McapTestWriter(const std::string& path, const McapWriterOptions& options);
  // Schema + Channel with message_encoding "cdr"; returns the channel id.
  std::uint16_t AddChannel(const std::string& topic, const std::string& schema_name);
  void AddMessage(std::uint16_t channel, std::uint64_t log_time_ns, const Bytes& data);
  // Ends the data section, writes the summary (if asked) and the footer.
  void Finish();
  const std::vector<WrittenChunk>& chunks() const { return chunks_; }
  std::uint64_t size() const { return offset_; }

 private:
  void Write(const Bytes& bytes);
  void Record(std::uint8_t op, const Bytes& content, Bytes& to);
  void Emit(std::uint8_t op, const Bytes& content);  // a record of the data section
  void CloseChunk();

  McapWriterOptions options_;
  std::ofstream out_;
  std::uint64_t offset_ = 0;
  std::uint32_t crc_ = 0;
  Bytes chunk_;  // uncompressed records of the open chunk
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::vector<WrittenChunk> chunks_;
  Bytes schemas_, channels_, chunk_indexes_;  // summary groups
  std::map<std::uint16_t, std::uint64_t> counts_;
  std::uint64_t messages_ = 0, first_ns_ = 0, last_ns_ = 0;
  std::uint16_t next_id_ = 1;
};

// CRC-32 (ISO-HDLC, as zlib and MCAP), bitwise.
std::uint32_t TestCrc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0);

// XCDR1 with the 4-byte encapsulation header; alignment relative to after it.
class CdrWriter {
 public:
  explicit CdrWriter(bool little_endian = true);
  void U8(std::uint8_t v);
  void U32(std::uint32_t v);
  void I32(std::int32_t v) { U32(static_cast<std::uint32_t>(v)); }
  void F64(double v);
  void String(const std::string& s);
  void ByteSequence(const std::uint8_t* data, std::size_t n);
  void Header(std::int64_t stamp_ns, const std::string& frame_id);
  Bytes Finish() const { return bytes_; }

 private:
  void Align(std::size_t n);
  void Raw(const void* p, std::size_t n);
  bool little_;
  Bytes bytes_;
};

// sensor_msgs/msg/Image of `pixels` (rows copied at `step`, 0: packed).
Bytes ImageMessage(std::int64_t stamp_ns, const cv::Mat& pixels, const std::string& encoding,
                   bool little_endian = true, std::uint32_t step = 0);
Bytes CompressedImageMessage(std::int64_t stamp_ns, const std::string& format, const Bytes& data);
Bytes ImuMessage(std::int64_t stamp_ns, const double gyro[3], const double accel[3],
                 bool little_endian = true);
// PoseStamped, PoseWithCovarianceStamped or Odometry, by schema name.
Bytes PoseMessage(const std::string& schema_name, std::int64_t stamp_ns, const double xyz[3],
                  const double qxyzw[4], bool little_endian = true);

void WriteBytes(const std::string& path, const Bytes& bytes);
Bytes ReadBytes(const std::string& path);

}  // namespace flue::import::testing
