#pragma once

// rosbag2's SQLite3 storage (.db3, rosbag2_storage_sqlite3), in recording.h's
// terms: the topics table (id, name, type, serialization_format, ...) and the
// messages table (id, topic_id, timestamp, data), read through SQLite in row
// order, which is the order the recorder wrote them (no sort over the blobs).
// The schema and metadata tables of newer versions are not needed. A damaged
// file gives every row SQLite can read before the damage, and the row it
// stopped at.

#include <string>

#include "import/recording.h"

namespace flue::import {

// True when `path` starts with SQLite's "SQLite format 3\0". flue::IoError when unreadable.
bool IsSqliteFile(const std::string& path);

// flue::InputError for an SQLite file without rosbag2's two tables.
RecordingReport ReadRosbag2Sqlite(const std::string& path, const RecordingReadOptions& options,
                                  const RecordingCallback& on_message);

}  // namespace flue::import
