#include "io/project_db.h"

#include <cerrno>
#include <chrono>

#include <signal.h>
#include <sqlite3.h>
#include <unistd.h>

#include "io/error.h"
#include "io/sqlite_statement.h"

namespace flue::io {
namespace {

double NowUnixS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Every statement's error names the file as a project database.
class Statement : public SqliteStatement {
 public:
  Statement(sqlite3* db, const std::string& path, const char* sql)
      : SqliteStatement(db, path, sql, "a flue project database") {}
};

// A process that recorded "running" and is gone was killed.
bool Alive(std::int64_t pid) {
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

}  // namespace

ProjectDatabase::ProjectDatabase(const std::string& path) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw IoError(path + ": cannot open the project database: " + message);
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    Exec("PRAGMA journal_mode=WAL");
    Exec(
        "CREATE TABLE IF NOT EXISTS jobs (id INTEGER PRIMARY KEY, kind TEXT NOT NULL, "
        "workspace TEXT NOT NULL, input TEXT NOT NULL, status TEXT NOT NULL, message TEXT, "
        "pid INTEGER, started REAL, finished REAL)");
    Exec(
        "CREATE TABLE IF NOT EXISTS stages (id INTEGER PRIMARY KEY, job INTEGER NOT NULL "
        "REFERENCES jobs(id), name TEXT NOT NULL, status TEXT NOT NULL, log TEXT, message TEXT, "
        "seconds REAL, started REAL)");
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

ProjectDatabase::~ProjectDatabase() { sqlite3_close(db_); }

void ProjectDatabase::Exec(const char* sql) const {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error != nullptr ? error : "unknown error";
    sqlite3_free(error);
    throw InputError(path_ + ": not a flue project database (" + message + ")");
  }
}

std::int64_t ProjectDatabase::StartJob(const std::string& kind, const std::string& workspace,
                                       const std::string& input) {
  Statement s(db_, path_,
              "INSERT INTO jobs (kind, workspace, input, status, pid, started) "
              "VALUES (?, ?, ?, 'running', ?, ?)");
  s.Bind(1, kind).Bind(2, workspace).Bind(3, input).Bind(4, std::int64_t{::getpid()});
  s.Bind(5, NowUnixS()).Step();
  return sqlite3_last_insert_rowid(db_);
}

void ProjectDatabase::FinishJob(std::int64_t job, const std::string& status,
                                const std::string& message) {
  Statement s(db_, path_, "UPDATE jobs SET status = ?, message = ?, finished = ? WHERE id = ?");
  s.Bind(1, status).Bind(2, message).Bind(3, NowUnixS()).Bind(4, job).Step();
}

std::int64_t ProjectDatabase::StartStage(std::int64_t job, const std::string& name,
                                         const std::string& log) {
  Statement s(
      db_, path_,
      "INSERT INTO stages (job, name, status, log, started) VALUES (?, ?, 'running', ?, ?)");
  s.Bind(1, job).Bind(2, name).Bind(3, log).Bind(4, NowUnixS()).Step();
  return sqlite3_last_insert_rowid(db_);
}

void ProjectDatabase::FinishStage(std::int64_t stage, const std::string& status, double seconds,
                                  const std::string& message) {
  Statement s(db_, path_, "UPDATE stages SET status = ?, seconds = ?, message = ? WHERE id = ?");
  s.Bind(1, status).Bind(2, seconds).Bind(3, message).Bind(4, stage).Step();
}

std::vector<JobRecord> ProjectDatabase::Jobs() const {
  Statement s(db_, path_,
              "SELECT id, kind, workspace, input, status, message, started, finished, pid "
              "FROM jobs ORDER BY id DESC");
  std::vector<JobRecord> out;
  while (s.Step()) {
    JobRecord j;
    j.id = s.Int(0);
    j.kind = s.Text(1);
    j.workspace = s.Text(2);
    j.input = s.Text(3);
    j.status = s.Text(4);
    j.message = s.Text(5);
    j.started_unix_s = s.Double(6);
    j.finished_unix_s = s.Double(7);
    if (j.status == "running" && !Alive(s.Int(8))) j.status = "interrupted";
    out.push_back(std::move(j));
  }
  return out;
}

std::vector<StageRecord> ProjectDatabase::Stages(std::int64_t job) const {
  Statement s(db_, path_,
              "SELECT stages.id, stages.name, stages.status, stages.log, stages.message, "
              "stages.seconds, jobs.pid, jobs.status FROM stages JOIN jobs ON jobs.id = stages.job "
              "WHERE stages.job = ? ORDER BY stages.id");
  s.Bind(1, job);
  std::vector<StageRecord> out;
  while (s.Step()) {
    StageRecord r;
    r.id = s.Int(0);
    r.job = job;
    r.name = s.Text(1);
    r.status = s.Text(2);
    r.log = s.Text(3);
    r.message = s.Text(4);
    r.seconds = s.Double(5);
    if (r.status == "running" && s.Text(7) == "running" && !Alive(s.Int(6)))
      r.status = "interrupted";
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace flue::io
