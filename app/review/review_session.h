#pragma once

// One review session on a project, without GL: what the operator sees (the
// viewport, layer opacities), the defect form, selection and undo, and the
// source images of a wall point. flue-review's window and its --script both
// drive it through the same methods, so a replayed session changes the project
// exactly as the mouse would.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/review/review_model.h"
#include "io/dataset.h"
#include "io/project_db.h"

namespace flue::review {

enum class MarkMode { kPan, kPoint, kBox };

class ReviewSession {
 public:
  // Opens the project and what it names. flue::InputError when the project
  // is missing or not a database, or names no wall; a flight that cannot be
  // loaded is not fatal: FlightProblem() says why and source images are off.
  explicit ReviewSession(const std::string& project_path);

  const io::WallImageGrid& wall() const { return wall_; }
  const std::optional<io::DeepZoomInfo>& colour() const { return colour_; }
  const std::optional<io::DeepZoomInfo>& deviation() const { return deviation_; }
  const io::Dataset* flight() const { return flight_ ? &*flight_ : nullptr; }
  const std::string& FlightProblem() const { return flight_problem_; }
  const std::string& project_path() const { return project_path_; }
  const std::string& mesh_path() const { return mesh_path_; }  // empty: none named
  io::ProjectDatabase& db() { return *db_; }

  Viewport view;
  float colour_opacity = 1.0f;
  float deviation_opacity = 0.0f;
  bool show_grid = true;
  MarkMode mode = MarkMode::kPan;
  io::DefectRecord form;  // category, severity, note of the next defect

  // Defects as the database has them now (refreshed after every change).
  const std::vector<io::DefectRecord>& defects() const { return defects_; }
  std::optional<std::int64_t> selected;

  // A click at `screen`: in point mode adds a defect there; in pan mode
  // selects the defect under it (within `pick_px`) and looks up its images.
  // Returns the id of an added defect.
  std::optional<std::int64_t> Click(const Eigen::Vector2d& screen, double pick_px = 10);
  // A drag from a to b in box mode adds a box defect; returns its id.
  std::optional<std::int64_t> Box(const Eigen::Vector2d& a, const Eigen::Vector2d& b);
  void RemoveSelected();
  void UpdateSelected(const io::DefectRecord& changed);
  bool Undo();  // false when there is nothing to undo
  std::size_t UndoDepth() const { return undo_.size(); }

  // The images that saw the wall at image pixel `image_px` (best first), kept
  // as the current inspection candidates.
  const std::vector<SourceView>& Inspect(const Eigen::Vector2d& image_px);
  const std::vector<SourceView>& views() const { return views_; }
  const std::optional<Eigen::Vector2d>& inspected() const { return inspected_; }
  // Makes view k the selected defect's inspection image and its pose the
  // defect's inspection pose: where the vehicle was, and the heading of the
  // camera's axis, in the wall's chimney frame (as in the paper, the chosen
  // image defines the pose the reinspection flies).
  void ChooseView(std::size_t k);

  // Suggestions (`flue defects suggest`, issue 27): the open ones by score,
  // highest first, and how many were decided. `suggestion` is the one under
  // review; while `reviewing_suggestions`, Enter and Delete decide it (the
  // window's keys), else Delete removes the selected defect.
  const std::vector<io::SuggestionRecord>& suggestions() const { return suggestions_; }
  std::size_t AcceptedSuggestions() const { return accepted_suggestions_; }
  std::size_t RejectedSuggestions() const { return rejected_suggestions_; }
  std::optional<std::int64_t> suggestion;
  bool reviewing_suggestions = false;
  // Reviews open suggestion `id`: the view centres on it, zoomed so that it
  // fills about a third of the screen (and no closer than 4 screen pixels an
  // image pixel), and its source images are looked up.
  void ShowSuggestion(std::int64_t id);
  // The next (delta 1) or previous (-1) open suggestion by score after the
  // current one, wrapping; the first when none is current. False when none is open.
  bool StepSuggestion(int delta);
  // The current suggestion becomes a defect (category and severity guessed,
  // editable: it is selected) and the next one is shown; returns the
  // defect's id. Reject keeps it as rejected. Both can be undone.
  std::optional<std::int64_t> AcceptSuggestion();
  void RejectSuggestion();

  // Reads defects and suggestions again (another connection changed them:
  // the window's suggestion run).
  void Reload() { Refresh(); }

  void SelectDefect(std::int64_t id);  // and centre it
  // The defect under a screen point, nearest first.
  std::optional<std::int64_t> DefectAt(const Eigen::Vector2d& screen, double pick_px) const;
  Eigen::Vector2d DefectImagePx(const io::DefectRecord& d) const;

 private:
  struct UndoStep {
    enum Kind { kAdded, kRemoved, kUpdated, kDecided } kind;
    io::DefectRecord before;
    std::int64_t suggestion = 0;  // kDecided: the suggestion accepted or rejected
  };
  // Where open suggestion `id` is in suggestions_ (its size when not there).
  std::size_t SuggestionIndex(std::int64_t id) const;
  // After a decision: the open suggestion now at `index` in score order (the
  // one that followed the decided one; or the last), shown; none when all
  // are decided.
  void ShowSuggestionAt(std::size_t index);
  std::int64_t Add(io::DefectRecord d);
  void Refresh();

  std::string project_path_, mesh_path_;
  std::unique_ptr<io::ProjectDatabase> db_;
  io::WallImageGrid wall_;
  std::optional<io::DeepZoomInfo> colour_, deviation_;
  std::optional<io::Dataset> flight_;
  std::string flight_problem_;
  std::vector<io::DefectRecord> defects_;
  std::vector<io::SuggestionRecord> suggestions_;
  std::size_t accepted_suggestions_ = 0, rejected_suggestions_ = 0;
  std::vector<UndoStep> undo_;
  std::vector<SourceView> views_;
  std::optional<Eigen::Vector2d> inspected_;
};

}  // namespace flue::review
