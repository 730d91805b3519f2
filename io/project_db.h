#pragma once

// The project database: one SQLite file (WAL journal, so a crash loses
// nothing committed and readers never block the writer) that records what
// flue ran on a project's data, for the review GUI and `flue jobs`. A job
// (one `flue dense` run, ...) has stages; each stage has a status, its time
// and its log file. A process that dies leaves its rows "running"; Jobs()
// reports those whose process is gone as "interrupted".

#include <cstdint>
#include <string>
#include <vector>

struct sqlite3;

namespace flue::io {

struct JobRecord {
  std::int64_t id = 0;
  std::string kind;       // "dense", ...
  std::string workspace;  // where its files are
  std::string input;      // the flight (or mesh) it ran on
  std::string status;     // running, done, failed, cancelled, interrupted
  std::string message;    // the error, for failed
  double started_unix_s = 0, finished_unix_s = 0;
};

struct StageRecord {
  std::int64_t id = 0;
  std::int64_t job = 0;
  std::string name;
  std::string
      status;       // running, done, kept (done by an earlier run), failed, cancelled, interrupted
  std::string log;  // path of its log file, empty for none
  std::string message;
  double seconds = 0;
};

class ProjectDatabase {
 public:
  // Opens or creates the file and its tables. flue::IoError when it cannot,
  // flue::InputError when the file is not a database.
  explicit ProjectDatabase(const std::string& path);
  ProjectDatabase(const ProjectDatabase&) = delete;
  ProjectDatabase& operator=(const ProjectDatabase&) = delete;
  ~ProjectDatabase();

  std::int64_t StartJob(const std::string& kind, const std::string& workspace,
                        const std::string& input);
  void FinishJob(std::int64_t job, const std::string& status, const std::string& message = {});
  std::int64_t StartStage(std::int64_t job, const std::string& name, const std::string& log);
  void FinishStage(std::int64_t stage, const std::string& status, double seconds,
                   const std::string& message = {});

  std::vector<JobRecord> Jobs() const;  // newest first
  std::vector<StageRecord> Stages(std::int64_t job) const;

 private:
  void Exec(const char* sql) const;
  std::string path_;
  sqlite3* db_ = nullptr;
};

}  // namespace flue::io
