#include "import/mcap_reader.h"

#include <cstring>
#include <filesystem>
#include <tuple>

#include <gtest/gtest.h>

#include "import/mcap_summary.h"
#include "io/error.h"
#include "tests/import/mcap_test_writer.h"
#include "tests/support/flight_fixture.h"

namespace flue::import {
namespace {

using testing::Bytes;
using testing::Compression;
using testing::McapTestWriter;
using testing::McapWriterOptions;

struct Sent {
  std::uint16_t channel;
  std::uint64_t t;
  Bytes data;
};

// 3 channels, `n` messages of distinct payloads (some large enough to span chunks).
std::vector<Sent> WriteSample(const std::string& path, const McapWriterOptions& options, int n = 60,
                              std::vector<testing::WrittenChunk>* chunks = nullptr) {
  McapTestWriter w(path, options);
  const std::uint16_t a = w.AddChannel("/a", "sensor_msgs/msg/Imu");
  const std::uint16_t b = w.AddChannel("/b", "geometry_msgs/msg/PoseStamped");
  const std::uint16_t c = w.AddChannel("/c", "sensor_msgs/msg/Image");
  std::vector<Sent> sent;
  for (int i = 0; i < n; ++i) {
    const std::uint16_t ch = i % 3 == 0 ? a : i % 3 == 1 ? b : c;
    Bytes data(ch == c ? 3000 + i : 16 + i);
    for (std::size_t k = 0; k < data.size(); ++k) data[k] = static_cast<std::uint8_t>(k * 7 + i);
    sent.push_back({ch, 1'000'000'000ull + 1'000'000ull * i, data});
    w.AddMessage(ch, sent.back().t, data);
  }
  w.Finish();
  if (chunks) *chunks = w.chunks();
  return sent;
}

McapReadReport ReadAll(const std::string& path, std::vector<Sent>& got,
                       std::vector<std::uint64_t>* indexes = nullptr) {
  return ReadMcap(path, {}, [&](const McapMessage& m) {
    got.push_back({static_cast<std::uint16_t>(m.channel->id), m.log_time_ns,
                   Bytes(m.data.begin(), m.data.end())});
    if (indexes) indexes->push_back(m.index);
  });
}

void ExpectPrefix(const std::vector<Sent>& sent, const std::vector<Sent>& got) {
  ASSERT_LE(got.size(), sent.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].channel, sent[i].channel) << i;
    EXPECT_EQ(got[i].t, sent[i].t) << i;
    EXPECT_EQ(got[i].data, sent[i].data) << i;
  }
}

class McapLayout : public ::testing::TestWithParam<std::tuple<bool, Compression, bool>> {};

TEST_P(McapLayout, ReadsEveryMessageInOrder) {
  io::testing::TempDir dir;
  McapWriterOptions options;
  std::tie(options.chunked, options.compression, options.summary) = GetParam();
  options.chunk_bytes = 8 << 10;
  const std::string path = dir / "rec.mcap";
  const std::vector<Sent> sent = WriteSample(path, options);
  std::vector<Sent> got;
  std::vector<std::uint64_t> indexes;
  const McapReadReport report = ReadAll(path, got, &indexes);
  EXPECT_TRUE(report.problems.items().empty()) << report.problems.items()[0].ToString();
  EXPECT_TRUE(report.data_end);
  EXPECT_FALSE(report.cut_at);
  ASSERT_EQ(got.size(), sent.size());
  ExpectPrefix(sent, got);
  for (std::size_t i = 0; i < indexes.size(); ++i) EXPECT_EQ(indexes[i], i / 3);
  EXPECT_EQ(report.profile, "ros2");
  ASSERT_EQ(report.channels.size(), 3u);
  EXPECT_EQ(report.channels.at(3).schema_name, "sensor_msgs/msg/Image");
  EXPECT_EQ(report.channels.at(2).topic, "/b");
  if (options.chunked) {
    EXPECT_GT(report.chunks, 3u);
  }

  const std::optional<McapSummary> summary = ReadMcapSummary(path);
  ASSERT_EQ(summary.has_value(), options.summary);
  if (summary) {
    EXPECT_TRUE(summary->problem.empty()) << summary->problem;
    EXPECT_EQ(summary->message_count, sent.size());
    EXPECT_EQ(summary->channel_message_counts.at(1), 20u);
    EXPECT_EQ(summary->channels.at(1).schema_name, "sensor_msgs/msg/Imu");
    EXPECT_EQ(summary->start_ns, sent.front().t);
    EXPECT_EQ(summary->end_ns, sent.back().t);
    EXPECT_EQ(summary->chunk_indexes, report.chunks);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, McapLayout,
    ::testing::Combine(::testing::Bool(),
                       ::testing::Values(Compression::kNone, Compression::kZstd, Compression::kLz4),
                       ::testing::Bool()));

TEST(Mcap, FileCutMidChunkKeepsEveryCompleteMessageBeforeTheCut) {
  for (Compression compression : {Compression::kNone, Compression::kZstd, Compression::kLz4}) {
    io::testing::TempDir dir;
    McapWriterOptions options;
    options.compression = compression;
    options.chunk_bytes = 16 << 10;
    const std::string path = dir / "rec.mcap";
    std::vector<testing::WrittenChunk> chunks;
    const std::vector<Sent> sent = WriteSample(path, options, 60, &chunks);
    ASSERT_GE(chunks.size(), 4u);
    const testing::WrittenChunk& cut_chunk = chunks[2];
    const std::uint64_t cut = cut_chunk.offset + cut_chunk.length * 3 / 4;
    std::filesystem::resize_file(path, cut);
    std::vector<Sent> got;
    const McapReadReport report = ReadAll(path, got);
    ASSERT_TRUE(report.cut_at);
    EXPECT_EQ(*report.cut_at, cut);
    EXPECT_FALSE(report.data_end);
    ExpectPrefix(sent, got);
    const std::size_t before = chunks[0].messages + chunks[1].messages;
    EXPECT_GE(got.size(), before);
    EXPECT_LT(got.size(), before + cut_chunk.messages);
    if (compression == Compression::kNone) {
      EXPECT_GT(got.size(), before);  // its first records
    }
    ASSERT_FALSE(report.problems.items().empty());
    const std::string message = report.problems.items().back().ToString();
    EXPECT_NE(message.find("byte " + std::to_string(cut_chunk.offset)), std::string::npos)
        << message;
    EXPECT_NE(message.find("ends at byte " + std::to_string(cut)), std::string::npos) << message;
  }
}

TEST(Mcap, BadChunkCrcSkipsThatChunkAndNamesIt) {
  io::testing::TempDir dir;
  McapWriterOptions options;
  options.compression = Compression::kNone;  // a flipped byte still "decompresses"
  options.chunk_bytes = 16 << 10;
  const std::string path = dir / "rec.mcap";
  std::vector<testing::WrittenChunk> chunks;
  const std::vector<Sent> sent = WriteSample(path, options, 60, &chunks);
  Bytes bytes = testing::ReadBytes(path);
  bytes[chunks[1].records_offset + 200] ^= 0x5a;
  testing::WriteBytes(path, bytes);
  std::vector<Sent> got;
  const McapReadReport report = ReadAll(path, got);
  EXPECT_EQ(report.chunks_skipped, 1u);
  EXPECT_EQ(got.size(), sent.size() - chunks[1].messages);
  bool named = false;
  for (const io::Problem& p : report.problems.items())
    named |= p.ToString().find("byte " + std::to_string(chunks[1].offset)) != std::string::npos &&
             p.message.find("CRC32") != std::string::npos;
  EXPECT_TRUE(named);

  std::vector<Sent> unchecked;
  McapReadOptions no_crc;
  no_crc.check_crc = false;
  ReadMcap(path, no_crc, [&](const McapMessage&) { unchecked.push_back({}); });
  EXPECT_EQ(unchecked.size(), sent.size());
}

TEST(Mcap, TruncatedRecordIsReportedWithItsOffset) {
  io::testing::TempDir dir;
  McapWriterOptions options;
  options.chunked = false;
  const std::string path = dir / "rec.mcap";
  const std::vector<Sent> sent = WriteSample(path, options, 10);
  // Cut inside the last message record: header + 9 records of schemas/channels/messages.
  Bytes bytes = testing::ReadBytes(path);
  std::size_t last_message = 0;
  for (std::size_t pos = 8; pos + 9 <= bytes.size();) {
    std::uint64_t n;
    std::memcpy(&n, &bytes[pos + 1], 8);
    if (bytes[pos] == 0x05) last_message = pos;
    if (bytes[pos] == 0x0F) break;
    pos += 9 + n;
  }
  std::filesystem::resize_file(path, last_message + 20);
  std::vector<Sent> got;
  const McapReadReport report = ReadAll(path, got);
  EXPECT_EQ(got.size(), sent.size() - 1);
  ExpectPrefix(sent, got);
  ASSERT_EQ(report.problems.items().size(), 1u);
  EXPECT_NE(report.problems.items()[0].place.find("byte " + std::to_string(last_message)),
            std::string::npos);
}

TEST(Mcap, DamagedRecordLengthStopsWithoutReadingIt) {
  io::testing::TempDir dir;
  McapWriterOptions options;
  options.chunk_bytes = 16 << 10;
  const std::string path = dir / "rec.mcap";
  std::vector<testing::WrittenChunk> chunks;
  const std::vector<Sent> sent = WriteSample(path, options, 60, &chunks);
  Bytes bytes = testing::ReadBytes(path);
  bytes[chunks[1].offset + 8] = 0x40;  // the length's top byte: about 4.6e18 bytes
  testing::WriteBytes(path, bytes);
  std::vector<Sent> got;
  const McapReadReport report = ReadAll(path, got);
  EXPECT_EQ(got.size(), chunks[0].messages);
  ExpectPrefix(sent, got);
  ASSERT_EQ(report.problems.items().size(), 1u);
  EXPECT_NE(report.problems.items()[0].ToString().find("byte " + std::to_string(chunks[1].offset)),
            std::string::npos);
  EXPECT_NE(report.problems.items()[0].message.find("length is probably damaged"),
            std::string::npos);
}

TEST(Mcap, NotAnMcapFileIsAnInputError) {
  io::testing::TempDir dir;
  io::testing::WriteFile(dir / "x.mcap", "#ROSBAG V2.0\nnot mcap");
  try {
    ReadMcap(dir / "x.mcap", {}, [](const McapMessage&) {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not an MCAP file"), std::string::npos);
  }
}

TEST(Mcap, BadSummaryCrcIsReportedAndTheSummaryNotUsed) {
  io::testing::TempDir dir;
  const std::string path = dir / "rec.mcap";
  WriteSample(path, McapWriterOptions{});
  Bytes bytes = testing::ReadBytes(path);
  bytes[bytes.size() - 8 - 4] ^= 0x01;  // the Footer's summary_crc
  testing::WriteBytes(path, bytes);
  const std::optional<McapSummary> summary = ReadMcapSummary(path);
  ASSERT_TRUE(summary);
  EXPECT_NE(summary->problem.find("CRC32"), std::string::npos);
  EXPECT_TRUE(summary->channels.empty());
}

}  // namespace
}  // namespace flue::import
