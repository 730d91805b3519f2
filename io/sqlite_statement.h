#pragma once

// One prepared SQLite statement with flue's errors: the two databases flue
// opens (COLMAP's, the project's) use it. Internal to flue_io.

#include <sqlite3.h>

#include <cstdint>
#include <string>

#include "io/error.h"

namespace flue::io {

class SqliteStatement {
 public:
  // `what` names the expected kind of file in the error, e.g. "a COLMAP database".
  SqliteStatement(sqlite3* db, const std::string& path, const char* sql, const char* what)
      : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw InputError(path + ": not " + what + " (" + sqlite3_errmsg(db) + ")");
  }
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;
  ~SqliteStatement() { sqlite3_finalize(stmt_); }

  sqlite3_stmt* get() { return stmt_; }
  SqliteStatement& Bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), -1, SQLITE_TRANSIENT);
    return *this;
  }
  SqliteStatement& Bind(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  SqliteStatement& Bind(int i, std::int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  // True for a row, false when done; flue::IoError otherwise.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw IoError(path_ + ": " + sqlite3_errmsg(db_));
  }
  std::string Text(int i) {
    const unsigned char* t = sqlite3_column_text(stmt_, i);
    return t != nullptr ? reinterpret_cast<const char*>(t) : "";
  }
  double Double(int i) { return sqlite3_column_double(stmt_, i); }
  std::int64_t Int(int i) { return sqlite3_column_int64(stmt_, i); }

 private:
  sqlite3* db_;
  std::string path_;
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace flue::io
