#pragma once

// The project database: one SQLite file (WAL journal, so a crash loses
// nothing committed and readers never block the writer) that records what
// flue ran on a project's data, for the review GUI and `flue jobs`. A job
// (one `flue dense` run, ...) has stages; each stage has a status, its time
// and its log file. A process that dies leaves its rows "running"; Jobs()
// reports those whose process is gone as "interrupted".
//
// A project also names its inputs (the wall, the flight, its poses, the mesh),
// stored relative to the database's folder so that a project folder can move,
// and holds the operator's defects. Removing a defect marks it removed, so
// that undo restores it with its id.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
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

// Defect categories, in the order a GUI offers them.
const std::vector<std::string>& DefectCategories();
inline constexpr int kMaxSeverity = 5;  // severity 1 (note it) .. 5 (act now)

struct DefectRecord {
  std::int64_t id = 0;
  // Position on the unwrapped wall (u, v in metres, the wall.json grid); a box
  // when width_m and height_m are positive, a point when both are 0, its centre
  // at (u_m, v_m).
  double u_m = 0, v_m = 0;
  double width_m = 0, height_m = 0;
  std::string category = "crack";
  int severity = 3;
  std::string note;
  std::string image;  // the source image chosen as the inspection view, empty for none
  // The inspection pose that image defines: its camera's centre (x, y, z, m)
  // and the heading of its optical axis (yaw, rad from +x), chimney frame.
  std::optional<std::array<double, 4>> view_pose;
  double created_unix_s = 0;
  bool removed = false;

  bool IsBox() const { return width_m > 0 && height_m > 0; }
  // Empty when valid, else what is wrong (unknown category, severity out of
  // range, a negative or half-given box size, a non-finite position).
  std::string Check() const;
};

// Which defects a list shows: one category (empty: all) and a least severity.
struct DefectFilter {
  std::string category;
  int min_severity = 1;
  bool Matches(const DefectRecord& d) const {
    return (category.empty() || d.category == category) && d.severity >= min_severity;
  }
};

// How a project is opened. kReadWrite creates the file and flue's tables
// where missing; kReadOnly writes nothing (the commands that only list, export
// or plan from a project).
enum class ProjectAccess { kReadWrite, kReadOnly };

class ProjectDatabase {
 public:
  // Opens (kReadWrite: or creates) the file and its tables. flue::InputError
  // when the file is not an SQLite database, or is one without flue's tables
  // (another program's file is never changed); flue::IoError when it cannot be
  // opened, or for kReadWrite when it or its folder (the WAL journal lives
  // beside it) is not writable.
  explicit ProjectDatabase(const std::string& path,
                           ProjectAccess access = ProjectAccess::kReadWrite);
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

  // Inputs by name ("wall", "flight", "poses", "mesh", ...). A relative path is
  // taken relative to the working directory and stored relative to the
  // database's folder; Inputs() returns them as usable paths again.
  void SetInput(const std::string& name, const std::string& path);
  std::map<std::string, std::string> Inputs() const;

  // Each change is committed at once. flue::InputError for an invalid defect
  // or an unknown id.
  std::int64_t AddDefect(const DefectRecord& defect);  // returns the new id
  void UpdateDefect(const DefectRecord& defect);       // by id, removed flag kept
  void RemoveDefect(std::int64_t id);
  void RestoreDefect(std::int64_t id);
  std::vector<DefectRecord> Defects(bool with_removed = false) const;  // by id
  DefectRecord Defect(std::int64_t id) const;

 private:
  void Exec(const char* sql) const;
  void RequireFlueSchema(bool read_only) const;
  bool HasColumn(const char* table, const char* column) const;
  void SetRemoved(std::int64_t id, bool removed);
  void RequireChanged(std::int64_t id) const;  // after an UPDATE by id
  std::string path_;
  sqlite3* db_ = nullptr;
};

}  // namespace flue::io
