#include "app/review/review_session.h"

#include <algorithm>
#include <filesystem>
#include <limits>

#include "io/error.h"
#include "pipeline/project.h"

namespace flue::review {
namespace fs = std::filesystem;

ReviewSession::ReviewSession(const std::string& project_path) : project_path_(project_path) {
  db_ = pipeline::OpenProject(project_path);
  wall_ = pipeline::ProjectWall(*db_, project_path);
  const auto inputs = db_->Inputs();
  if (inputs.contains("mesh")) mesh_path_ = inputs.at("mesh");
  if (!wall_.colour_dzi.empty()) colour_ = io::ReadDeepZoomInfo(wall_.colour_dzi);
  if (!wall_.deviation_dzi.empty()) deviation_ = io::ReadDeepZoomInfo(wall_.deviation_dzi);
  if (!colour_ && !deviation_)
    throw InputError(wall_.folder +
                     ": the wall has no Deep Zoom layers (run `flue unwrap` "
                     "without --no-dzi)");
  if (inputs.contains("flight")) {
    try {
      io::DatasetOptions o;
      o.root = inputs.at("flight");
      if (inputs.contains("poses")) o.poses_path = inputs.at("poses");
      flight_ = io::LoadDataset(o);
      if (flight_->trajectory.empty()) {
        flight_problem_ = o.root + ": the flight has no poses; source images are off";
        flight_.reset();
      }
    } catch (const std::exception& e) {
      flight_problem_ = e.what();
    }
  } else {
    flight_problem_ = "the project names no flight; source images are off";
  }
  view.Fit({wall_.width_px, wall_.height_px});
  Refresh();
}

void ReviewSession::Refresh() {
  defects_ = db_->Defects();
  suggestions_.clear();
  accepted_suggestions_ = rejected_suggestions_ = 0;
  for (io::SuggestionRecord& r : db_->Suggestions()) {
    if (r.status == "open")
      suggestions_.push_back(std::move(r));
    else
      ++(r.status == "accepted" ? accepted_suggestions_ : rejected_suggestions_);
  }
  if (suggestion &&
      std::none_of(suggestions_.begin(), suggestions_.end(),
                   [&](const io::SuggestionRecord& r) { return r.id == *suggestion; })) {
    suggestion.reset();  // decided, or replaced by a new run
    reviewing_suggestions = false;
  }
}

std::size_t ReviewSession::SuggestionIndex(std::int64_t id) const {
  return static_cast<std::size_t>(
      std::find_if(suggestions_.begin(), suggestions_.end(),
                   [&](const io::SuggestionRecord& r) { return r.id == id; }) -
      suggestions_.begin());
}

void ReviewSession::ShowSuggestion(std::int64_t id) {
  const std::size_t i = SuggestionIndex(id);
  if (i == suggestions_.size())
    throw InputError(project_path_ + ": no open suggestion " + std::to_string(id));
  const io::SuggestionRecord& r = suggestions_[i];
  suggestion = id;
  reviewing_suggestions = true;
  const Eigen::Vector2d a = wall_.ImageAt({r.u_min_m, r.v_min_m});
  const Eigen::Vector2d b = wall_.ImageAt({r.u_max_m, r.v_max_m});
  view.centre = (a + b) / 2;
  const Eigen::Vector2d extent = (a - b).cwiseAbs().cwiseMax(1.0);
  view.zoom = std::min(4.0, (view.screen_px.array() / (3 * extent.array())).minCoeff());
  if (flight_) Inspect(view.centre);
}

bool ReviewSession::StepSuggestion(int delta) {
  if (suggestions_.empty()) return false;
  const std::size_t n = suggestions_.size();
  std::size_t i = delta >= 0 ? 0 : n - 1;
  if (suggestion && SuggestionIndex(*suggestion) < n)
    i = (SuggestionIndex(*suggestion) + (delta >= 0 ? 1 : n - 1)) % n;
  ShowSuggestion(suggestions_[i].id);
  return true;
}

void ReviewSession::ShowSuggestionAt(std::size_t index) {
  suggestion.reset();
  if (suggestions_.empty()) {
    reviewing_suggestions = false;
    return;
  }
  ShowSuggestion(suggestions_[std::min(index, suggestions_.size() - 1)].id);
}

std::optional<std::int64_t> ReviewSession::AcceptSuggestion() {
  if (!suggestion) return std::nullopt;
  const std::int64_t id = *suggestion;
  const std::size_t index = SuggestionIndex(id);
  const std::int64_t defect = db_->AcceptSuggestion(id);
  undo_.push_back({UndoStep::kDecided, db_->Defect(defect), id});
  Refresh();
  selected = defect;
  ShowSuggestionAt(index);
  return defect;
}

void ReviewSession::RejectSuggestion() {
  if (!suggestion) return;
  const std::int64_t id = *suggestion;
  const std::size_t index = SuggestionIndex(id);
  db_->RejectSuggestion(id);
  undo_.push_back({UndoStep::kDecided, {}, id});
  Refresh();
  ShowSuggestionAt(index);
}

Eigen::Vector2d ReviewSession::DefectImagePx(const io::DefectRecord& d) const {
  return wall_.ImageAt({d.u_m, d.v_m});
}

std::optional<std::int64_t> ReviewSession::DefectAt(const Eigen::Vector2d& screen,
                                                    double pick_px) const {
  std::optional<std::int64_t> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (const io::DefectRecord& d : defects_) {
    const Eigen::Vector2d c = view.ScreenAt(DefectImagePx(d));
    // A box is picked anywhere inside it, a point within pick_px.
    const Eigen::Vector2d half =
        Eigen::Vector2d(d.width_m, d.height_m) / wall_.MetresPerPx() * view.zoom / 2;
    const Eigen::Vector2d off = (screen - c).cwiseAbs() - half;
    const double dist = off.cwiseMax(0).norm();
    if (dist <= pick_px && dist < best_d) {
      best_d = dist;
      best = d.id;
    }
  }
  return best;
}

std::int64_t ReviewSession::Add(io::DefectRecord d) {
  d.id = 0;
  d.removed = false;
  d.created_unix_s = 0;
  const std::int64_t id = db_->AddDefect(d);
  d.id = id;
  undo_.push_back({UndoStep::kAdded, d});
  Refresh();
  selected = id;
  return id;
}

std::optional<std::int64_t> ReviewSession::Click(const Eigen::Vector2d& screen, double pick_px) {
  const Eigen::Vector2d image = view.ImageAt(screen);
  if (mode == MarkMode::kPoint) {
    io::DefectRecord d = form;
    const Eigen::Vector2d uv = wall_.UvAt(image);
    d.u_m = uv.x();
    d.v_m = uv.y();
    d.width_m = d.height_m = 0;
    const std::int64_t id = Add(d);
    if (flight_) Inspect(image);
    return id;
  }
  selected = DefectAt(screen, pick_px);
  if (selected) reviewing_suggestions = false;
  if (flight_) Inspect(selected ? DefectImagePx(db_->Defect(*selected)) : image);
  return std::nullopt;
}

std::optional<std::int64_t> ReviewSession::Box(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  if (mode != MarkMode::kBox) return std::nullopt;
  const Eigen::Vector2d uv_a = wall_.UvAt(view.ImageAt(a)), uv_b = wall_.UvAt(view.ImageAt(b));
  io::DefectRecord d = form;
  d.u_m = (uv_a.x() + uv_b.x()) / 2;
  d.v_m = (uv_a.y() + uv_b.y()) / 2;
  d.width_m = std::abs(uv_a.x() - uv_b.x());
  d.height_m = std::abs(uv_a.y() - uv_b.y());
  if (!(d.width_m > 0 && d.height_m > 0)) return std::nullopt;  // a click, not a box
  const std::int64_t id = Add(d);
  if (flight_) Inspect(DefectImagePx(d));
  return id;
}

void ReviewSession::RemoveSelected() {
  if (!selected) return;
  const io::DefectRecord before = db_->Defect(*selected);
  db_->RemoveDefect(before.id);
  undo_.push_back({UndoStep::kRemoved, before});
  selected.reset();
  Refresh();
}

void ReviewSession::UpdateSelected(const io::DefectRecord& changed) {
  if (!selected) return;
  const io::DefectRecord before = db_->Defect(*selected);
  io::DefectRecord d = changed;
  d.id = before.id;
  db_->UpdateDefect(d);
  undo_.push_back({UndoStep::kUpdated, before});
  Refresh();
}

bool ReviewSession::Undo() {
  if (undo_.empty()) return false;
  const UndoStep step = undo_.back();
  undo_.pop_back();
  switch (step.kind) {
    case UndoStep::kAdded:
      db_->RemoveDefect(step.before.id);
      if (selected == step.before.id) selected.reset();
      break;
    case UndoStep::kRemoved:
      db_->RestoreDefect(step.before.id);
      selected = step.before.id;
      break;
    case UndoStep::kUpdated:
      db_->UpdateDefect(step.before);
      break;
    case UndoStep::kDecided:  // open again, and under review
      db_->ReopenSuggestion(step.suggestion);
      if (selected && selected == step.before.id) selected.reset();
      Refresh();
      ShowSuggestion(step.suggestion);
      return true;
  }
  Refresh();
  return true;
}

const std::vector<SourceView>& ReviewSession::Inspect(const Eigen::Vector2d& image_px) {
  inspected_ = image_px;
  views_.clear();
  if (flight_) {
    const Eigen::Vector2d uv = wall_.UvAt(image_px);
    views_ = ImagesSeeing(*flight_, wall_.WorldPoint(uv), wall_.WorldInwardNormal(uv));
  }
  return views_;
}

void ReviewSession::ChooseView(std::size_t k) {
  if (!selected || k >= views_.size()) return;
  io::DefectRecord d = db_->Defect(*selected);
  const fs::path path = views_[k].path;
  const fs::path root = flight_ ? fs::path(flight_->root) : fs::path();
  const fs::path relative = path.lexically_relative(root);
  d.image = !relative.empty() && *relative.begin() != ".." ? relative.string() : path.string();
  const Eigen::Isometry3d chimney_from_world = wall_.axis.ChimneyFromWorld();
  const Eigen::Vector3d at = chimney_from_world * views_[k].world_from_body.translation();
  const Eigen::Vector3d axis =
      chimney_from_world.linear() * views_[k].world_from_cam.linear().col(2);
  d.view_pose = std::array<double, 4>{at.x(), at.y(), at.z(), std::atan2(axis.y(), axis.x())};
  UpdateSelected(d);
}

void ReviewSession::SelectDefect(std::int64_t id) {
  const io::DefectRecord d = db_->Defect(id);
  selected = id;
  reviewing_suggestions = false;
  view.centre = DefectImagePx(d);
  if (flight_) Inspect(view.centre);
}

}  // namespace flue::review
