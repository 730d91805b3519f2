// ProjectDatabase's suggestions (project_db.h): a table of their own, made by
// the first write, so a project that never ran `flue defects suggest` is
// unchanged and reading one never writes.

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/project_db.h"
#include "io/sqlite_statement.h"

namespace flue::io {
namespace {

constexpr const char* kColumns =
    "id, category, score, depth_mm, sigmas, area_m2, length_m, polyline, shape, u_min, u_max, "
    "v_min, v_max, status, defect, created";

class Statement : public SqliteStatement {
 public:
  Statement(sqlite3* db, const std::string& path, const std::string& sql)
      : SqliteStatement(db, path, sql.c_str(), "a flue project database") {}
};

SuggestionRecord Read(Statement& s) {
  SuggestionRecord r;
  r.id = s.Int(0);
  r.category = s.Text(1);
  r.score = s.Double(2);
  r.depth_mm = s.Double(3);
  r.sigmas = s.Double(4);
  r.area_m2 = s.Double(5);
  r.length_m = s.Double(6);
  r.polyline = s.Int(7) != 0;
  const nlohmann::json shape = nlohmann::json::parse(s.Text(8), nullptr, false);
  if (shape.is_array())
    for (const nlohmann::json& p : shape)
      if (p.is_array() && p.size() == 2 && p[0].is_number() && p[1].is_number())
        r.shape_uv.push_back({p[0].get<double>(), p[1].get<double>()});
  r.u_min_m = s.Double(9);
  r.u_max_m = s.Double(10);
  r.v_min_m = s.Double(11);
  r.v_max_m = s.Double(12);
  r.status = s.Text(13);
  r.defect_id = s.Int(14);
  r.created_unix_s = s.Double(15);
  return r;
}

// The defect categories a guess maps to (DefectCategories()).
std::string DefectCategoryOf(const std::string& guess) {
  const auto& known = DefectCategories();
  if (std::find(known.begin(), known.end(), guess) != known.end()) return guess;
  return "other";
}

}  // namespace

bool SuggestionRecord::Overlaps(double u0, double u1, double v0, double v1, double margin) const {
  return u_min_m - margin <= u1 + margin && u0 - margin <= u_max_m + margin &&
         v_min_m - margin <= v1 + margin && v0 - margin <= v_max_m + margin;
}

int SuggestionRecord::GuessedSeverity() const {
  const double depth = std::abs(depth_mm);
  int severity = 3;
  if (category == "crack") {
    severity = length_m < 0.3 ? 2 : length_m < 1 ? 3 : 4;
    if (depth >= 10) ++severity;
  } else if (category == "missing_brick") {
    severity = area_m2 > 0.1 ? 5 : 4;
  } else if (category == "spalling") {
    severity = area_m2 > 0.25 ? 5 : depth >= 20 ? 4 : 3;
  }
  return std::clamp(severity, 1, kMaxSeverity);
}

bool ProjectDatabase::HasTable(const char* table) const {
  Statement s(db_, path_, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
  s.Bind(1, std::string(table));
  return s.Step();
}

std::int64_t ProjectDatabase::AddSuggestion(const SuggestionRecord& r) {
  Exec(
      "CREATE TABLE IF NOT EXISTS suggestions (id INTEGER PRIMARY KEY, category TEXT NOT NULL, "
      "score REAL, depth_mm REAL, sigmas REAL, area_m2 REAL, length_m REAL, polyline INTEGER, "
      "shape TEXT, u_min REAL, u_max REAL, v_min REAL, v_max REAL, status TEXT NOT NULL, "
      "defect INTEGER, created REAL)");
  nlohmann::json shape = nlohmann::json::array();
  for (const auto& p : r.shape_uv) shape.push_back({p[0], p[1]});
  Statement s(db_, path_,
              "INSERT INTO suggestions (category, score, depth_mm, sigmas, area_m2, length_m, "
              "polyline, shape, u_min, u_max, v_min, v_max, status, defect, created) VALUES (?, "
              "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.Bind(1, r.category).Bind(2, r.score).Bind(3, r.depth_mm).Bind(4, r.sigmas);
  s.Bind(5, r.area_m2).Bind(6, r.length_m).Bind(7, std::int64_t{r.polyline ? 1 : 0});
  s.Bind(8, shape.dump()).Bind(9, r.u_min_m).Bind(10, r.u_max_m).Bind(11, r.v_min_m);
  s.Bind(12, r.v_max_m).Bind(13, r.status).Bind(14, r.defect_id);
  s.Bind(15, r.created_unix_s > 0
                 ? r.created_unix_s
                 : std::chrono::duration<double>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count());
  s.Step();
  return sqlite3_last_insert_rowid(db_);
}

std::vector<SuggestionRecord> ProjectDatabase::Suggestions(const std::string& status) const {
  std::vector<SuggestionRecord> out;
  if (!HasTable("suggestions")) return out;
  Statement s(db_, path_,
              std::string("SELECT ") + kColumns + " FROM suggestions" +
                  (status.empty() ? "" : " WHERE status = ?") + " ORDER BY score DESC, id");
  if (!status.empty()) s.Bind(1, status);
  while (s.Step()) out.push_back(Read(s));
  return out;
}

SuggestionRecord ProjectDatabase::Suggestion(std::int64_t id) const {
  if (HasTable("suggestions")) {
    Statement s(db_, path_, std::string("SELECT ") + kColumns + " FROM suggestions WHERE id = ?");
    s.Bind(1, id);
    if (s.Step()) return Read(s);
  }
  throw InputError(path_ + ": no suggestion " + std::to_string(id) +
                   " (`flue defects suggest PROJECT --list` lists them)");
}

void ProjectDatabase::RequireOpenSuggestion(std::int64_t id) const {
  const SuggestionRecord r = Suggestion(id);
  if (r.status != "open")
    throw InputError(path_ + ": suggestion " + std::to_string(id) + " was already " + r.status);
}

std::int64_t ProjectDatabase::AcceptSuggestion(std::int64_t id, int severity) {
  RequireOpenSuggestion(id);
  const SuggestionRecord r = Suggestion(id);
  DefectRecord d;
  d.u_m = (r.u_min_m + r.u_max_m) / 2;
  d.v_m = (r.v_min_m + r.v_max_m) / 2;
  d.width_m = std::max(r.u_max_m - r.u_min_m, 0.005);
  d.height_m = std::max(r.v_max_m - r.v_min_m, 0.005);
  d.category = DefectCategoryOf(r.category);
  d.severity = severity > 0 ? severity : r.GuessedSeverity();
  char note[160];
  std::snprintf(note, sizeof note, "suggested %s, %.1f mm %s, %.1f sigma",
                r.category.c_str(), std::abs(r.depth_mm), r.depth_mm >= 0 ? "deep" : "proud",
                r.sigmas);
  d.note = note;
  Exec("BEGIN");
  try {
    const std::int64_t defect = AddDefect(d);
    Statement s(db_, path_, "UPDATE suggestions SET status = 'accepted', defect = ? WHERE id = ?");
    s.Bind(1, defect).Bind(2, id).Step();
    Exec("COMMIT");
    return defect;
  } catch (...) {
    Exec("ROLLBACK");
    throw;
  }
}

void ProjectDatabase::RejectSuggestion(std::int64_t id) {
  RequireOpenSuggestion(id);
  Statement s(db_, path_, "UPDATE suggestions SET status = 'rejected' WHERE id = ?");
  s.Bind(1, id).Step();
}

void ProjectDatabase::ReopenSuggestion(std::int64_t id) {
  const SuggestionRecord r = Suggestion(id);
  if (r.status == "open")
    throw InputError(path_ + ": suggestion " + std::to_string(id) + " is open already");
  Exec("BEGIN");
  try {
    if (r.status == "accepted" && r.defect_id > 0) RemoveDefect(r.defect_id);
    Statement s(db_, path_, "UPDATE suggestions SET status = 'open', defect = 0 WHERE id = ?");
    s.Bind(1, id).Step();
    Exec("COMMIT");
  } catch (...) {
    Exec("ROLLBACK");
    throw;
  }
}

std::size_t ProjectDatabase::RemoveOpenSuggestions() {
  if (!HasTable("suggestions")) return 0;
  Statement s(db_, path_, "DELETE FROM suggestions WHERE status = 'open'");
  s.Step();
  return static_cast<std::size_t>(sqlite3_changes(db_));
}

}  // namespace flue::io
