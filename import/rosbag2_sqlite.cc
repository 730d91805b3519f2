#include "import/rosbag2_sqlite.h"

#include <sqlite3.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>

#include "io/error.h"
#include "io/sqlite_statement.h"

namespace flue::import {

namespace {

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};

}  // namespace

bool IsSqliteFile(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw IoError(path + ": cannot open: " + std::strerror(errno));
  char magic[16] = {};
  const bool yes = std::fread(magic, 1, 16, f) == 16 && std::memcmp(magic, "SQLite format 3", 16) == 0;
  std::fclose(f);
  return yes;
}

RecordingReport ReadRosbag2Sqlite(const std::string& path, const RecordingReadOptions& options,
                                  const RecordingCallback& on_message) {
  RecordingReport report;
  report.format = "rosbag2 SQLite3";
  report.profile = "ros2";
  report.library = "rosbag2_storage_sqlite3";
  std::error_code ec;
  report.file_bytes = std::filesystem::file_size(path, ec);
  sqlite3* raw = nullptr;
  if (sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string why = raw ? sqlite3_errmsg(raw) : "out of memory";
    sqlite3_close(raw);
    throw InputError(path + ": cannot open as SQLite: " + why);
  }
  std::unique_ptr<sqlite3, DbCloser> db(raw);
  {
    io::SqliteStatement topics(db.get(), path,
                               "SELECT id, name, type, serialization_format FROM topics",
                               "a rosbag2 SQLite3 bag (no topics table)");
    while (true) {
      bool row = false;
      try {
        row = topics.Step();
      } catch (const IoError& e) {
        throw InputError(std::string(e.what()) + " (reading the topics table)");
      }
      if (!row) break;
      const std::int64_t id = topics.Int(0);
      if (id < 0 || id > 0xffffffff) {
        report.problems.Error(path + ": topics row " + std::to_string(id), "topic id out of range; skipped");
        continue;
      }
      RecordingChannel& c = report.channels[static_cast<std::uint32_t>(id)];
      c.id = static_cast<std::uint32_t>(id);
      c.topic = topics.Text(1);
      c.schema_name = topics.Text(2);
      c.message_encoding = topics.Text(3);
      c.schema_encoding = "ros2msg";
    }
  }
  std::int64_t max_id = 0;
  {
    io::SqliteStatement last(db.get(), path, "SELECT max(id) FROM messages",
                             "a rosbag2 SQLite3 bag (no messages table)");
    try {
      if (last.Step()) max_id = last.Int(0);
    } catch (const IoError& e) {
      report.problems.Error(path, std::string("the messages table is damaged: ") + e.what());
    }
  }
  io::SqliteStatement rows(db.get(), path,
                           "SELECT id, topic_id, timestamp, data FROM messages ORDER BY id",
                           "a rosbag2 SQLite3 bag (no messages table)");
  std::map<std::uint32_t, std::uint64_t> counts;
  std::int64_t last_row = 0;
  while (true) {
    bool row = false;
    try {
      row = rows.Step();
    } catch (const IoError& e) {
      report.problems.Error(path + ": messages row " + std::to_string(last_row + 1),
                            std::string("SQLite stopped reading (") + e.what() +
                                "): the file is damaged; the " +
                                std::to_string(report.messages) + " messages before are kept");
      break;
    }
    if (!row) break;
    RecordedMessage m;
    m.where = RecordedMessage::Where::kRow;
    last_row = rows.Int(0);
    m.offset = static_cast<std::uint64_t>(last_row);
    const std::int64_t topic_id = rows.Int(1);
    const auto channel = report.channels.find(static_cast<std::uint32_t>(topic_id));
    if (topic_id < 0 || channel == report.channels.end()) {
      report.problems.Error(m.Place(path), "message of topic id " + std::to_string(topic_id) +
                                               ", which the topics table lacks; skipped");
      continue;
    }
    m.channel = &channel->second;
    const std::int64_t t = rows.Int(2);
    m.log_time_ns = t > 0 ? static_cast<std::uint64_t>(t) : 0;
    m.publish_time_ns = m.log_time_ns;
    m.index = counts[m.channel->id]++;
    const auto* blob = static_cast<const std::uint8_t*>(sqlite3_column_blob(rows.get(), 3));
    m.data = {blob, static_cast<std::size_t>(sqlite3_column_bytes(rows.get(), 3))};
    ++report.messages;
    on_message(m);
    if (report.messages % 64 == 0)
      ReportProgress(options.progress, {"reading", static_cast<std::size_t>(last_row),
                                        static_cast<std::size_t>(std::max<std::int64_t>(max_id, 0))});
  }
  report.bytes_read = report.file_bytes;
  return report;
}

}  // namespace flue::import
