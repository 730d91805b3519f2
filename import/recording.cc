#include "import/recording.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <tuple>

#include <yaml-cpp/yaml.h>

#include "import/mcap_bytes.h"
#include "import/mcap_reader.h"
#include "import/mcap_summary.h"
#include "import/ros1_bag.h"
#include "import/rosbag2_sqlite.h"
#include "io/error.h"

namespace flue::import {

namespace fs = std::filesystem;

std::string RecordedMessage::Place(const std::string& file) const {
  std::string place = file + ": " + (channel ? channel->topic : std::string("?")) + " message " +
                      std::to_string(index);
  switch (where) {
    case Where::kChunk:
      return place + " (chunk at byte " + std::to_string(chunk_offset.value_or(0)) +
             ", record at byte " + std::to_string(offset) + " of its data)";
    case Where::kFileOffset: return place + " (record at byte " + std::to_string(offset) + ")";
    case Where::kRow: return place + " (messages row " + std::to_string(offset) + ")";
    case Where::kNone: break;
  }
  return place;
}

namespace {

enum class Kind { kMcap, kRos1, kSqlite, kOther };

Kind KindOf(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw IoError(path + ": cannot open: " + std::strerror(errno));
  std::uint8_t head[16] = {};
  const std::size_t n = std::fread(head, 1, sizeof(head), f);
  std::fclose(f);
  if (n >= 8 && std::memcmp(head, mcap::kMagic, 8) == 0) return Kind::kMcap;
  if (n >= 13 && std::memcmp(head, "#ROSBAG V2.0\n", 13) == 0) return Kind::kRos1;
  if (n >= 16 && std::memcmp(head, "SQLite format 3", 16) == 0) return Kind::kSqlite;
  if (n >= 9 && std::memcmp(head, "#ROSBAG V", 9) == 0)
    throw InputError(path + ": a ROS bag of an older format (" +
                     std::string(reinterpret_cast<const char*>(head), 12) +
                     "); flue reads format 2.0 (`rosbag fix` or `rosbag reindex` convert it)");
  return Kind::kOther;
}

RecordingReport ReadFile(const std::string& path, const RecordingReadOptions& options,
                         const RecordingCallback& on_message) {
  switch (KindOf(path)) {
    case Kind::kMcap: {
      const std::optional<McapSummary> summary = ReadMcapSummary(path);
      RecordingReport report = ReadMcap(path, options, on_message);
      if (summary && !summary->problem.empty()) report.problems.Warning(path, summary->problem);
      if (summary && summary->problem.empty()) {
        report.indexed = true;
        if (summary->has_statistics) {
          report.indexed_messages = summary->message_count;
          if (summary->message_count != report.messages)
            report.problems.Warning(path, "the summary counts " +
                                              std::to_string(summary->message_count) +
                                              " messages, " + std::to_string(report.messages) +
                                              " were read");
        }
      }
      return report;
    }
    case Kind::kRos1: return ReadRos1Bag(path, options, on_message);
    case Kind::kSqlite: return ReadRosbag2Sqlite(path, options, on_message);
    case Kind::kOther: break;
  }
  throw InputError(path +
                   ": not a recording flue reads (MCAP, ROS 1 bag format 2.0, rosbag2 SQLite3 "
                   ".db3, or a rosbag2 folder with metadata.yaml)");
}

// A rosbag2 folder: metadata.yaml names the storage and the files, in order.
RecordingReport ReadFolder(const std::string& dir, const RecordingReadOptions& options,
                           const RecordingCallback& on_message) {
  const fs::path metadata = fs::path(dir) / "metadata.yaml";
  if (!fs::exists(metadata))
    throw InputError(dir + ": a folder without metadata.yaml is not a rosbag2 bag; name the "
                           "recording file itself");
  std::vector<std::string> files;
  try {
    const YAML::Node root = YAML::LoadFile(metadata.string());
    const YAML::Node info = root["rosbag2_bagfile_information"];
    if (!info) throw InputError(metadata.string() + ": no rosbag2_bagfile_information");
    const std::string compression =
        info["compression_format"] ? info["compression_format"].as<std::string>() : "";
    if (!compression.empty())
      throw InputError(metadata.string() + ": the bag is compressed (" + compression + ", mode " +
                       (info["compression_mode"] ? info["compression_mode"].as<std::string>()
                                                 : std::string("?")) +
                       "); decompress it first (`ros2 bag decompress`), flue reads plain files");
    for (const YAML::Node& f : info["relative_file_paths"]) files.push_back(f.as<std::string>());
  } catch (const YAML::Exception& e) {
    throw InputError(metadata.string() + ": line " + std::to_string(e.mark.line + 1) + ": " +
                     e.msg);
  }
  if (files.empty()) throw InputError(metadata.string() + ": relative_file_paths lists no file");
  RecordingReport total;
  // One channel per (topic, type, encoding) over all files; message indices run on.
  std::map<std::tuple<std::string, std::string, std::string>, std::uint32_t> ids;
  std::map<std::uint32_t, std::uint64_t> counts;
  for (const std::string& name : files) {
    const std::string path = (fs::path(dir) / name).string();
    if (!fs::exists(path)) {
      total.problems.Error(path, "listed in metadata.yaml but missing; skipped");
      continue;
    }
    RecordingReport part = ReadFile(path, options, [&](const RecordedMessage& m) {
      const RecordingChannel& c = *m.channel;
      const auto key = std::make_tuple(c.topic, c.schema_name, c.message_encoding);
      auto it = ids.find(key);
      if (it == ids.end()) {
        it = ids.emplace(key, static_cast<std::uint32_t>(ids.size())).first;
        RecordingChannel copy = c;
        copy.id = it->second;
        total.channels[it->second] = copy;
      }
      RecordedMessage renamed = m;
      renamed.channel = &total.channels[it->second];
      renamed.index = counts[it->second]++;
      on_message(renamed);
    });
    for (const auto& [id, c] : part.channels) {  // channels without messages too
      const auto key = std::make_tuple(c.topic, c.schema_name, c.message_encoding);
      if (ids.count(key)) continue;
      const auto next = static_cast<std::uint32_t>(ids.size());
      ids[key] = next;
      RecordingChannel copy = c;
      copy.id = next;
      total.channels[next] = copy;
    }
    total.format = "rosbag2 folder (" + part.format + ")";
    total.profile = part.profile;
    total.library = part.library;
    total.file_bytes += part.file_bytes;
    total.bytes_read += part.bytes_read;
    total.chunks += part.chunks;
    total.chunks_skipped += part.chunks_skipped;
    total.messages += part.messages;
    total.data_end = part.data_end;
    if (part.cut_at && !total.cut_at) total.cut_at = part.cut_at;
    total.problems.Append(part.problems);
  }
  return total;
}

}  // namespace

RecordingReport ReadRecording(const std::string& path, const RecordingReadOptions& options,
                              const RecordingCallback& on_message) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return ReadFolder(path, options, on_message);
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file");
  return ReadFile(path, options, on_message);
}

}  // namespace flue::import
