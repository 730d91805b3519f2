#include "io/project_db.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <filesystem>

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

const std::vector<std::string>& DefectCategories() {
  static const std::vector<std::string> categories = {
      "crack", "missing_brick", "spalling", "joint", "deposit", "corrosion", "other"};
  return categories;
}

std::string DefectRecord::Check() const {
  const auto& c = DefectCategories();
  if (std::find(c.begin(), c.end(), category) == c.end()) {
    std::string known;
    for (const std::string& k : c) known += (known.empty() ? "" : ", ") + k;
    return "unknown defect category '" + category + "' (known: " + known + ")";
  }
  if (severity < 1 || severity > kMaxSeverity)
    return "defect severity must be 1.." + std::to_string(kMaxSeverity) + ", got " +
           std::to_string(severity);
  if (!std::isfinite(u_m) || !std::isfinite(v_m)) return "defect position must be finite";
  if (!(width_m >= 0) || !(height_m >= 0)) return "defect box size must not be negative";
  if ((width_m > 0) != (height_m > 0)) return "a defect box needs both a width and a height";
  if (view_pose)
    for (const double x : *view_pose)
      if (!std::isfinite(x)) return "a defect's inspection pose must be finite";
  return {};
}

// Writing needs the file and its folder (SQLite's WAL and shared-memory
// files are made beside it): said as such, not as "not a flue project".
void RequireWritable(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::absolute(path).parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw IoError(path + ": folder " + folder.string() + " does not exist");
  if (::access(folder.c_str(), W_OK) != 0)
    throw IoError(path + ": folder " + folder.string() +
                  " not writable (the project database keeps its journal beside it); make it "
                  "writable, or copy the project somewhere that is");
  if (fs::exists(path) && ::access(path.c_str(), W_OK) != 0)
    throw IoError(path + ": file not writable; make it writable (chmod u+w)");
}

ProjectDatabase::ProjectDatabase(const std::string& path, ProjectAccess access) : path_(path) {
  const bool read_only = access == ProjectAccess::kReadOnly;
  if (!read_only) RequireWritable(path);
  const int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw IoError(path + ": cannot open the project database: " + message);
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    RequireFlueSchema(read_only);
    if (read_only) return;
    Exec("PRAGMA journal_mode=WAL");
    Exec(
        "CREATE TABLE IF NOT EXISTS jobs (id INTEGER PRIMARY KEY, kind TEXT NOT NULL, "
        "workspace TEXT NOT NULL, input TEXT NOT NULL, status TEXT NOT NULL, message TEXT, "
        "pid INTEGER, started REAL, finished REAL)");
    Exec(
        "CREATE TABLE IF NOT EXISTS stages (id INTEGER PRIMARY KEY, job INTEGER NOT NULL "
        "REFERENCES jobs(id), name TEXT NOT NULL, status TEXT NOT NULL, log TEXT, message TEXT, "
        "seconds REAL, started REAL)");
    Exec("CREATE TABLE IF NOT EXISTS inputs (name TEXT PRIMARY KEY, path TEXT NOT NULL)");
    Exec(
        "CREATE TABLE IF NOT EXISTS defects (id INTEGER PRIMARY KEY, u REAL NOT NULL, "
        "v REAL NOT NULL, width REAL NOT NULL, height REAL NOT NULL, category TEXT NOT NULL, "
        "severity INTEGER NOT NULL, note TEXT, image TEXT, created REAL, removed INTEGER "
        "NOT NULL DEFAULT 0, view_x REAL, view_y REAL, view_z REAL, view_yaw REAL)");
    // Columns added since the table first shipped.
    for (const char* column : {"view_x", "view_y", "view_z", "view_yaw"})
      if (!HasColumn("defects", column))
        Exec(("ALTER TABLE defects ADD COLUMN " + std::string(column) + " REAL").c_str());
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

ProjectDatabase::~ProjectDatabase() { sqlite3_close(db_); }

// A database with tables, none of them flue's, is another program's: refused
// before anything is written to it. Read-only, flue's tables must all be there
// as this version reads them.
void ProjectDatabase::RequireFlueSchema(bool read_only) const {
  static const char* const kTables[] = {"jobs", "stages", "inputs", "defects"};
  std::vector<std::string> tables;
  Statement s(db_, path_, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
  while (s.Step()) tables.push_back(s.Text(0));
  std::size_t flue_tables = 0;
  for (const char* t : kTables)
    flue_tables += std::count(tables.begin(), tables.end(), t) > 0 ? 1 : 0;
  if (flue_tables == 0 && (!tables.empty() || read_only)) {
    std::string names;
    for (std::size_t i = 0; i < tables.size() && i < 5; ++i)
      names += (i > 0 ? ", " : "") + tables[i];
    throw InputError(path_ + ": not a flue project database (" +
                     (tables.empty()
                          ? std::string("it has no tables")
                          : "its tables are " + names + (tables.size() > 5 ? ", ..." : "")) +
                     "; none of flue's jobs, inputs, defects); left unchanged");
  }
  if (!read_only) return;
  const bool current = flue_tables == std::size(kTables) && HasColumn("defects", "view_yaw");
  if (!current)
    throw InputError(path_ +
                     ": a project of an older flue; open it once with a command that "
                     "writes (`flue project " +
                     path_ + "`) to bring its tables up to date");
}

bool ProjectDatabase::HasColumn(const char* table, const char* column) const {
  Statement s(db_, path_, ("PRAGMA table_info(" + std::string(table) + ")").c_str());
  while (s.Step())
    if (s.Text(1) == column) return true;
  return false;
}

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

namespace {
// Four values from `first`: the pose, or NULLs.
void BindViewPose(SqliteStatement& s, int first, const std::optional<std::array<double, 4>>& pose) {
  for (int k = 0; k < 4; ++k) {
    if (pose)
      s.Bind(first + k, (*pose)[static_cast<std::size_t>(k)]);
    else
      sqlite3_bind_null(s.get(), first + k);
  }
}

std::filesystem::path FolderOf(const std::string& db_path) {
  return std::filesystem::absolute(db_path).parent_path();
}
}  // namespace

void ProjectDatabase::SetInput(const std::string& name, const std::string& path) {
  if (name.empty()) throw InputError("a project input needs a name");
  const std::filesystem::path absolute = std::filesystem::absolute(path).lexically_normal();
  const std::filesystem::path relative = absolute.lexically_relative(FolderOf(path_));
  Statement s(db_, path_, "INSERT OR REPLACE INTO inputs (name, path) VALUES (?, ?)");
  s.Bind(1, name).Bind(2, relative.empty() ? absolute.string() : relative.string()).Step();
}

std::map<std::string, std::string> ProjectDatabase::Inputs() const {
  Statement s(db_, path_, "SELECT name, path FROM inputs");
  std::map<std::string, std::string> out;
  while (s.Step()) {
    const std::filesystem::path p = s.Text(1);
    out[s.Text(0)] = (p.is_absolute() ? p : (FolderOf(path_) / p).lexically_normal()).string();
  }
  return out;
}

std::int64_t ProjectDatabase::AddDefect(const DefectRecord& d) {
  if (const std::string e = d.Check(); !e.empty()) throw InputError(e);
  Statement s(db_, path_,
              "INSERT INTO defects (u, v, width, height, category, severity, note, image, "
              "created, view_x, view_y, view_z, view_yaw) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
              "?, ?, ?)");
  s.Bind(1, d.u_m).Bind(2, d.v_m).Bind(3, d.width_m).Bind(4, d.height_m).Bind(5, d.category);
  s.Bind(6, std::int64_t{d.severity}).Bind(7, d.note).Bind(8, d.image);
  s.Bind(9, d.created_unix_s > 0 ? d.created_unix_s : NowUnixS());
  BindViewPose(s, 10, d.view_pose);
  s.Step();
  return sqlite3_last_insert_rowid(db_);
}

void ProjectDatabase::UpdateDefect(const DefectRecord& d) {
  if (const std::string e = d.Check(); !e.empty()) throw InputError(e);
  Statement s(db_, path_,
              "UPDATE defects SET u = ?, v = ?, width = ?, height = ?, category = ?, "
              "severity = ?, note = ?, image = ?, view_x = ?, view_y = ?, view_z = ?, "
              "view_yaw = ? WHERE id = ?");
  s.Bind(1, d.u_m).Bind(2, d.v_m).Bind(3, d.width_m).Bind(4, d.height_m).Bind(5, d.category);
  s.Bind(6, std::int64_t{d.severity}).Bind(7, d.note).Bind(8, d.image);
  BindViewPose(s, 9, d.view_pose);
  s.Bind(13, d.id).Step();
  RequireChanged(d.id);
}

void ProjectDatabase::RequireChanged(std::int64_t id) const {
  if (sqlite3_changes(db_) == 0) throw InputError(path_ + ": no defect " + std::to_string(id));
}

void ProjectDatabase::SetRemoved(std::int64_t id, bool removed) {
  Statement s(db_, path_, "UPDATE defects SET removed = ? WHERE id = ?");
  s.Bind(1, std::int64_t{removed ? 1 : 0}).Bind(2, id).Step();
  RequireChanged(id);
}

void ProjectDatabase::RemoveDefect(std::int64_t id) { SetRemoved(id, true); }
void ProjectDatabase::RestoreDefect(std::int64_t id) { SetRemoved(id, false); }

namespace {
constexpr const char* kDefectColumns =
    "SELECT id, u, v, width, height, category, severity, note, image, created, removed, "
    "view_x, view_y, view_z, view_yaw FROM defects ";

DefectRecord DefectFrom(SqliteStatement& s) {
  DefectRecord d;
  d.id = s.Int(0);
  d.u_m = s.Double(1);
  d.v_m = s.Double(2);
  d.width_m = s.Double(3);
  d.height_m = s.Double(4);
  d.category = s.Text(5);
  d.severity = static_cast<int>(s.Int(6));
  d.note = s.Text(7);
  d.image = s.Text(8);
  d.created_unix_s = s.Double(9);
  d.removed = s.Int(10) != 0;
  if (sqlite3_column_type(s.get(), 11) != SQLITE_NULL)
    d.view_pose = std::array<double, 4>{s.Double(11), s.Double(12), s.Double(13), s.Double(14)};
  return d;
}
}  // namespace

std::vector<DefectRecord> ProjectDatabase::Defects(bool with_removed) const {
  Statement s(
      db_, path_,
      (std::string(kDefectColumns) + (with_removed ? "" : "WHERE removed = 0 ") + "ORDER BY id")
          .c_str());
  std::vector<DefectRecord> out;
  while (s.Step()) out.push_back(DefectFrom(s));
  return out;
}

DefectRecord ProjectDatabase::Defect(std::int64_t id) const {
  Statement s(db_, path_, (std::string(kDefectColumns) + "WHERE id = ?").c_str());
  s.Bind(1, id);
  if (!s.Step()) throw InputError(path_ + ": no defect " + std::to_string(id));
  return DefectFrom(s);
}

}  // namespace flue::io
