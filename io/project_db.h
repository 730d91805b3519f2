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
// A defect candidate that `flue defects suggest` found, kept apart from the
// confirmed defects until the operator accepts (it becomes a defect) or
// rejects it (kept, so that a later run does not propose it again).
struct SuggestionRecord {
  std::int64_t id = 0;
  std::string category;  // the guess: crack, missing_brick, spalling, displaced
  double score = 0, depth_mm = 0, sigmas = 0, area_m2 = 0, length_m = 0;
  bool polyline = false;  // shape_uv is a crack's centre line, else a region's outline
  std::vector<std::array<double, 2>> shape_uv;  // (u, v) metres on the wall
  double u_min_m = 0, u_max_m = 0, v_min_m = 0, v_max_m = 0;
  std::string status = "open";  // open, accepted, rejected
  std::int64_t defect_id = 0;   // accepted: the defect made from it
  double created_unix_s = 0;
  // The box of two records overlap (touching counts), `margin_m` added to each side.
  bool Overlaps(double u_min, double u_max, double v_min, double v_max, double margin_m) const;
  // The severity an accepted suggestion starts with (the operator edits it):
  // a crack 2 (< 0.3 m long), 3 (< 1 m) or 4, one more when 10 mm deep or
  // more; a missing brick 4, 5 over 0.1 m^2 (several bricks); spalling 3, 4
  // when 20 mm deep or more, 5 over 0.25 m^2; anything else 3.
  int GuessedSeverity() const;
};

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

  // Suggestions (io/project_suggestions.cc), by score, highest first; `status`
  // empty: all. The table is made by the first write.
  std::int64_t AddSuggestion(const SuggestionRecord& suggestion);
  std::vector<SuggestionRecord> Suggestions(const std::string& status = {}) const;
  SuggestionRecord Suggestion(std::int64_t id) const;
  // The defect made from an open suggestion (its box, guessed category
  // mapped to DefectCategories(), severity given, 0: GuessedSeverity());
  // returns the defect's id. flue::InputError for an unknown id or one
  // already decided.
  std::int64_t AcceptSuggestion(std::int64_t id, int severity = 0);
  void RejectSuggestion(std::int64_t id);
  // Undoes an accept (the defect it made is removed, as RemoveDefect does) or
  // a reject: the suggestion is open again. flue::InputError for an unknown id
  // or an open one.
  void ReopenSuggestion(std::int64_t id);
  std::size_t RemoveOpenSuggestions();  // returns how many

 private:
  void Exec(const char* sql) const;
  void RequireFlueSchema(bool read_only) const;
  bool HasColumn(const char* table, const char* column) const;
  void SetRemoved(std::int64_t id, bool removed);
  void RequireChanged(std::int64_t id) const;  // after an UPDATE by id
  bool HasTable(const char* table) const;
  void RequireOpenSuggestion(std::int64_t id) const;
  std::string path_;
  sqlite3* db_ = nullptr;
};

}  // namespace flue::io
