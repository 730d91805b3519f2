// flue-review's app: the wall and its overlays, the panels, the input, and
// the frame loop that runs them (the script's commands are in
// review_app_script.cc).

#include "app/review/review_app.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>

#define GLFW_INCLUDE_NONE  // GL comes through flue's loader (gui_renderer)
#include <GLFW/glfw3.h>    // for the F key's code, as ImGui's GLFW backend maps keys
#include <imgui_stdlib.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/review/wall_overlay.h"
#include "io/mesh_file.h"

namespace flue::review {
namespace {

void CategoryCombo(const char* label, std::string& category) {
  if (ImGui::BeginCombo(label, category.c_str())) {
    for (const std::string& c : io::DefectCategories())
      if (ImGui::Selectable(c.c_str(), c == category)) category = c;
    ImGui::EndCombo();
  }
}

}  // namespace

App::App(AppOptions options) : o_(std::move(options)), cache_(o_.cache_tiles) { Open(o_.project); }

int App::Run(Platform& platform) {
  platform_ = &platform;
  renderer_ = std::make_unique<GuiRenderer>(
      [&platform](const char* name) { return platform.ProcAddress(name); });
  cache_.set_renderer(renderer_.get());
  const Eigen::Vector2i size = platform.FramebufferSize();
  std::unique_ptr<GuiRenderer::Offscreen> target;
  if (platform.headless())
    target = std::make_unique<GuiRenderer::Offscreen>(*renderer_, size.x(), size.y());
  if (!o_.script.empty()) {
    try {
      script_.emplace(o_.script);
    } catch (const InputError& e) {
      StopScript(e.what());
    }
  }
  while (!platform.ShouldClose() && !quit_) {
    platform.NewFrame();
    const auto frame_start = Clock::now();
    RunScript();
    if (quit_) break;
    if (platform.headless() && !ScriptHasMore()) {
      std::cerr << "flue-review: the script ended without quit; headless, so stopping\n";
      break;
    }
    Frame(platform);
    if (key_down_ >= 0) {  // the frame saw it pressed; the next sees it released
      ImGui::GetIO().KeysDown[key_down_] = false;
      key_down_ = -1;
    }
    if (bench_frames_left_ > 0) BenchFrame(frame_start);
    if (wait_frames_ > 0) --wait_frames_;
  }
  // GL objects go while the context lives.
  target.reset();
  ReleaseTexture(renderer_.get(), shown_image_);
  scene_.reset();
  cache_.Clear();
  return exit_code_;
}

// A suggestion run that ended: its message, and the session reads the new
// suggestions.
void App::PollSuggest() {
  if (const std::optional<SuggestRunner::Outcome> out = suggest_.Take()) {
    messages_.Add(out->message);
    if (session_) messages_.Guarded([&] { session_->Reload(); });
    if (wait_for_suggest_ && !out->ok) StopScript(script_->Where() + ": " + out->message);
    wait_for_suggest_ = false;
  }
}

void App::Frame(Platform& platform) {
  PollSuggest();
  ImGui::NewFrame();
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  if (session_) session_->view.screen_px = {display.x, display.y};
  if (bench_frames_left_ > 0 && session_) session_->view.Pan(bench_step_);
  HandleInput();
  DrawWall();
  DrawPanels();
  ImGui::Render();
  const Eigen::Vector2i fb = platform.FramebufferSize();
  renderer_->Clear(fb.x(), fb.y());
  if (view3d_ && scene_)
    messages_.Guarded([&] {
      scene_->Draw(orbit_.ClipFromWorld(static_cast<double>(fb.x()) / std::max(1, fb.y())), fb.x(),
                   fb.y());
    });
  renderer_->Render(ImGui::GetDrawData(), fb.x(), fb.y());
  if (!screenshot_.empty()) WriteScreenshot(fb.x(), fb.y());
  platform.Present();
}

void App::Open(const std::string& path) {
  try {
    session_ = std::make_unique<ReviewSession>(path);
    if (!session_->FlightProblem().empty()) messages_.Add(session_->FlightProblem());
  } catch (const std::exception& e) {
    session_.reset();
    open_error_ = e.what();
    std::cerr << "flue-review: " << open_error_ << "\n";
    exit_code_ = 2;
  }
}

void App::HandleInput() {
  if (!session_) return;
  ImGuiIO& io = ImGui::GetIO();
  ReviewSession& s = *session_;
  const Eigen::Vector2d mouse(io.MousePos.x, io.MousePos.y);
  if (view3d_) {  // orbit: drag turns, wheel moves in and out
    if (!io.WantCaptureMouse) {
      if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
        orbit_.yaw_deg -= 0.3 * io.MouseDelta.x;
        orbit_.pitch_deg = std::clamp(orbit_.pitch_deg + 0.3 * io.MouseDelta.y, -89.0, 89.0);
      }
      if (io.MouseWheel != 0) orbit_.distance_m *= std::pow(0.85, io.MouseWheel);
    }
    return;
  }
  if (!io.WantCaptureMouse) {
    if (io.MouseWheel != 0) s.view.ZoomAbout(mouse, std::pow(1.25, io.MouseWheel));
    const bool pan_drag =
        ImGui::IsMouseDragging(ImGuiMouseButton_Middle) ||
        (s.mode == MarkMode::kPan && ImGui::IsMouseDragging(ImGuiMouseButton_Left));
    if (pan_drag) s.view.Pan({io.MouseDelta.x, io.MouseDelta.y});
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) drag_start_ = mouse;
    if (ImGui::IsMouseReleased(ImGuiMouseButton_Left) && drag_start_) {
      const bool moved = (mouse - *drag_start_).norm() > 3;
      if (s.mode == MarkMode::kBox && moved)
        messages_.Guarded([&] { s.Box(*drag_start_, mouse); });
      else if (!moved)
        messages_.Guarded([&] { s.Click(mouse); });
      drag_start_.reset();
    }
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Right))
      messages_.Guarded([&] { s.Inspect(s.view.ImageAt(mouse)); });
    if (ImGui::IsMousePosValid()) cursor_ = mouse;
  } else {
    cursor_.reset();
  }
  // Keys by their GLFW codes (ImGui 1.86 indexes KeysDown by the backend's
  // codes; the headless platform and the script's `key` use the same).
  if (!io.WantCaptureKeyboard) {
    const auto pressed = [](int key) { return ImGui::IsKeyPressed(key, false); };
    if (io.KeyCtrl && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Z)))
      messages_.Guarded([&] { s.Undo(); });
    // Not while a suggestion run replaces the open suggestions underneath.
    const bool deciding = s.reviewing_suggestions && s.suggestion && !suggest_.running();
    // While reviewing suggestions Delete rejects, never removes a defect.
    if (pressed(GLFW_KEY_DELETE) && (deciding || !s.reviewing_suggestions))
      messages_.Guarded([&] { deciding ? s.RejectSuggestion() : s.RemoveSelected(); });
    if (deciding && (pressed(GLFW_KEY_ENTER) || pressed(GLFW_KEY_KP_ENTER)))
      messages_.Guarded([&] { s.AcceptSuggestion(); });
    if (pressed(GLFW_KEY_DOWN) || pressed(GLFW_KEY_RIGHT))
      messages_.Guarded([&] { s.StepSuggestion(1); });
    if (pressed(GLFW_KEY_UP) || pressed(GLFW_KEY_LEFT))
      messages_.Guarded([&] { s.StepSuggestion(-1); });
    if (pressed(GLFW_KEY_F)) s.view.Fit({s.wall().width_px, s.wall().height_px});
  }
}

void App::DrawLayer(ImDrawList* draw, const io::DeepZoomInfo& dzi, float opacity, int& budget) {
  if (opacity <= 0) return;
  const ImU32 tint = IM_COL32(255, 255, 255, static_cast<int>(255 * opacity));
  const ReviewSession& s = *session_;
  const int fine = LevelFor(dzi, s.view.zoom);
  const std::vector<TileDraw> tiles = VisibleTiles(dzi, s.view, fine);
  // The fine tiles, loading at most `budget` per frame so that a pan never
  // stalls on decoding.
  std::vector<const Texture*> textures(tiles.size());
  bool complete = true;
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const std::string path = dzi.TilePath(fine, tiles[i].key.col, tiles[i].key.row);
    const std::size_t before = cache_.loads();
    textures[i] = cache_.Get(path, budget > 0 || !screenshot_.empty());
    budget -= static_cast<int>(cache_.loads() - before);
    complete = complete && (textures[i] != nullptr || cache_.IsMissing(path));
  }
  // Where fine tiles are still loading, an eighth of the resolution under
  // them (1/64 of the tiles, always loaded).
  if (!complete && fine >= 3)
    for (const TileDraw& t : VisibleTiles(dzi, s.view, fine - 3))
      if (const Texture* tex = cache_.Get(dzi.TilePath(t.key.level, t.key.col, t.key.row), true))
        DrawTile(draw, *tex, t, tint);
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    if (textures[i] != nullptr) {
      DrawTile(draw, *textures[i], tiles[i], tint);
      continue;
    }
    const std::string path = dzi.TilePath(fine, tiles[i].key.col, tiles[i].key.row);
    if (!cache_.IsMissing(path)) continue;
    const ImVec2 a = Im(s.view.ScreenAt(tiles[i].image_rect.min()));
    const ImVec2 b = Im(s.view.ScreenAt(tiles[i].image_rect.max()));
    draw->AddRectFilled(a, b, IM_COL32(90, 90, 90, 255));
    draw->AddLine(a, b, IM_COL32(160, 60, 60, 255));
    if (reported_missing_.insert(path).second) messages_.Add("missing tile: " + path);
  }
}

void App::DrawTile(ImDrawList* draw, const Texture& tex, const TileDraw& t, ImU32 tint) const {
  const Viewport& view = session_->view;
  draw->AddImage(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(tex.id)),
                 Im(view.ScreenAt(t.image_rect.min())), Im(view.ScreenAt(t.image_rect.max())),
                 {0, 0}, {1, 1}, tint);
}

// Loads the project's mesh into the 3D view once; false (and a message)
// when there is none or it cannot be read.
bool App::EnsureScene() {
  if (scene_loaded_) return scene_ != nullptr;
  scene_loaded_ = true;
  ReviewSession& s = *session_;
  orbit_.Frame(s.wall());
  if (s.flight() != nullptr) {
    const io::Dataset& f = *s.flight();
    const Eigen::Isometry3d body_from_cam = f.cameras[0].calibration.cam_from_body.inverse();
    for (std::size_t i = 0; i < f.cameras[0].frames.size(); i += 10) {
      const io::PoseSample p = f.BodyPoseAtFrame(0, i);
      if (p.status == io::PoseLookup::kOk)
        trajectory_.push_back((p.world_from_body * body_from_cam).translation());
    }
  }
  if (s.mesh_path().empty()) {
    messages_.Add(
        "the project names no mesh (`flue project DB --mesh FILE`): the 3D view shows "
        "defects and paths only");
  } else {
    try {
      double edge_m = 0;
      const io::Mesh mesh = io::ReadMeshFile(s.mesh_path());
      const io::Mesh preview = PreviewMesh(mesh, 400000, &edge_m);
      auto scene = std::make_unique<Scene3d>(
          [this](const char* name) { return platform_->ProcAddress(name); });
      scene->SetMesh(preview);
      scene_ = std::move(scene);
      char text[200];
      if (edge_m > 0)
        std::snprintf(text, sizeof text,
                      "3D view: %zu of %zu faces (quadric decimation, mean edge %.0f mm)",
                      preview.faces.size(), mesh.faces.size(), edge_m * 1000);
      else
        std::snprintf(text, sizeof text, "3D view: all %zu faces", mesh.faces.size());
      messages_.Add(text);
    } catch (const std::exception& e) {
      messages_.Add(std::string("3D view: ") + e.what());
    }
  }
  return scene_ != nullptr;
}

void App::DrawWall() {
  ImDrawList* draw = ImGui::GetBackgroundDrawList();
  if (!session_) return;
  if (view3d_) {
    EnsureScene();
    Draw3dOverlay(draw, *session_, orbit_, trajectory_, missions_.plan());
    return;
  }
  int budget = o_.loads_per_frame;
  if (session_->colour()) DrawLayer(draw, *session_->colour(), session_->colour_opacity, budget);
  if (session_->deviation())
    DrawLayer(draw, *session_->deviation(), session_->deviation_opacity, budget);
  if (session_->show_grid) DrawGrid(draw, *session_);
  DrawSuggestions(draw, *session_);
  DrawDefects(draw, *session_, missions_.plan());
  if (drag_start_ && session_->mode == MarkMode::kBox && cursor_)  // the box being dragged
    draw->AddRect(Im(*drag_start_), Im(*cursor_), SeverityColour(session_->form.severity), 0, 0,
                  1.5f);
}

void App::DrawPanels() {
  if (!session_) {
    ImGui::SetNextWindowPos({20, 20}, ImGuiCond_Always);
    ImGui::Begin("flue-review", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    ImGui::TextColored({1, 0.4f, 0.4f, 1}, "Cannot open the project:");
    ImGui::TextWrapped("%s", open_error_.c_str());
    ImGui::InputText("project", &reopen_path_);
    if (ImGui::Button("Open")) Open(reopen_path_);
    ImGui::End();
    return;
  }
  ReviewSession& s = *session_;
  const io::WallImageGrid& w = s.wall();
  // Status bar: the cursor's place on the wall.
  ImGui::SetNextWindowPos({0, 0}, ImGuiCond_Always);
  ImGui::SetNextWindowSize({static_cast<float>(s.view.screen_px.x()), 0}, ImGuiCond_Always);
  ImGui::Begin("status", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoInputs |
                   ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoSavedSettings);
  if (cursor_) {
    const Eigen::Vector2d uv = w.UvAt(s.view.ImageAt(*cursor_));
    ImGui::Text("u %.3f m   v %.3f m   theta %.1f deg   height %.3f m   %.2f mm/screen px", uv.x(),
                uv.y(), w.ThetaDeg(uv), uv.y(), w.mm_per_px / s.view.zoom);
  } else {
    ImGui::Text("%s   %.2f mm/screen px", s.project_path().c_str(), w.mm_per_px / s.view.zoom);
  }
  ImGui::End();

  ImGui::SetNextWindowPos({static_cast<float>(s.view.screen_px.x()) - 340, 30},
                          ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize({330, static_cast<float>(s.view.screen_px.y()) - 40},
                           ImGuiCond_FirstUseEver);
  ImGui::Begin("Review");
  if (ImGui::CollapsingHeader("Layers", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (s.colour()) ImGui::SliderFloat("colour", &s.colour_opacity, 0, 1);
    if (s.deviation()) {
      ImGui::SliderFloat("deviation", &s.deviation_opacity, 0, 1);
      ImGui::Text("deviation: +-%.0f mm, + deeper", w.deviation_range_mm);
    }
    ImGui::Checkbox("height grid", &s.show_grid);
    ImGui::SameLine();
    ImGui::Checkbox("3D view", &view3d_);
    if (ImGui::Button("Fit (F)")) s.view.Fit({w.width_px, w.height_px});
  }
  if (ImGui::CollapsingHeader("Mark", ImGuiTreeNodeFlags_DefaultOpen)) {
    int mode = static_cast<int>(s.mode);
    ImGui::RadioButton("pan", &mode, 0);
    ImGui::SameLine();
    ImGui::RadioButton("point", &mode, 1);
    ImGui::SameLine();
    ImGui::RadioButton("box", &mode, 2);
    s.mode = static_cast<MarkMode>(mode);
    CategoryCombo("category", s.form.category);
    ImGui::SliderInt("severity", &s.form.severity, 1, io::kMaxSeverity);
    ImGui::InputText("note", &s.form.note);
    if (ImGui::Button("Undo (Ctrl+Z)")) messages_.Guarded([&] { s.Undo(); });
    ImGui::SameLine();
    ImGui::Text("%zu step(s)", s.UndoDepth());
  }
  if (ImGui::CollapsingHeader("Suggestions", s.suggestions().empty()
                                                 ? ImGuiTreeNodeFlags_None
                                                 : ImGuiTreeNodeFlags_DefaultOpen))
    SuggestionList(s);
  if (ImGui::CollapsingHeader("Defects", ImGuiTreeNodeFlags_DefaultOpen)) DefectList(s);
  if (ImGui::CollapsingHeader("Source images", ImGuiTreeNodeFlags_DefaultOpen)) SourceImages(s);
  if (ImGui::CollapsingHeader("Reinspection mission")) missions_.Draw(s, filter_);
  if (ImGui::CollapsingHeader("Jobs")) Jobs(s);
  if (!messages_.recent().empty() &&
      ImGui::CollapsingHeader("Messages", ImGuiTreeNodeFlags_DefaultOpen))
    for (const std::string& m : messages_.recent()) ImGui::TextWrapped("%s", m.c_str());
  ImGui::End();
}

void App::DefectList(ReviewSession& s) {
  ImGui::SetNextItemWidth(140);
  std::string& category = filter_.category;
  if (ImGui::BeginCombo("##filter", category.empty() ? "all categories" : category.c_str())) {
    if (ImGui::Selectable("all categories", category.empty())) category.clear();
    for (const std::string& c : io::DefectCategories())
      if (ImGui::Selectable(c.c_str(), c == category)) category = c;
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100);
  ImGui::SliderInt("min sev", &filter_.min_severity, 1, io::kMaxSeverity);
  ImGui::BeginChild("defects", {0, 140}, true);
  for (const io::DefectRecord& d : s.defects()) {
    if (!filter_.Matches(d)) continue;
    char text[256];
    std::snprintf(text, sizeof text, "%lld  %s  sev %d  %.2f, %.2f m  %s",
                  static_cast<long long>(d.id), d.category.c_str(), d.severity, d.u_m, d.v_m,
                  d.note.c_str());
    if (ImGui::Selectable(text, s.selected == d.id))
      messages_.Guarded([&] { s.SelectDefect(d.id); });
  }
  ImGui::EndChild();
  if (s.selected) {
    const auto it = std::find_if(s.defects().begin(), s.defects().end(),
                                 [&](const io::DefectRecord& d) { return d.id == *s.selected; });
    if (it != s.defects().end()) {
      io::DefectRecord edit = *it;
      bool changed = false;
      std::string category = edit.category;
      CategoryCombo("##edit category", category);
      changed |= category != edit.category;
      edit.category = category;
      changed |= ImGui::SliderInt("##edit severity", &edit.severity, 1, io::kMaxSeverity);
      ImGui::InputText("##edit note", &edit_note_);
      if (ImGui::IsItemDeactivatedAfterEdit()) {
        edit.note = edit_note_;
        changed = true;
      } else if (!ImGui::IsItemActive()) {
        edit_note_ = edit.note;
      }
      if (changed) messages_.Guarded([&] { s.UpdateSelected(edit); });
      if (ImGui::Button("Remove (Del)")) messages_.Guarded([&] { s.RemoveSelected(); });
      if (!edit.image.empty()) ImGui::TextWrapped("inspection view: %s", edit.image.c_str());
    }
  }
}

// The open suggestions by score; the keys decide the one under review.
void App::SuggestionList(ReviewSession& s) {
  if (suggest_.running()) {
    const float f = suggest_.total() > 0
                        ? static_cast<float>(suggest_.done()) / static_cast<float>(suggest_.total())
                        : 0.f;
    ImGui::ProgressBar(f, {200, 0});
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) suggest_.Cancel();
  } else if (ImGui::Button("Find suggestions")) {
    suggest_.Start(s.project_path());
  }
  ImGui::Text("%zu open, %zu accepted, %zu rejected", s.suggestions().size(),
              s.AcceptedSuggestions(), s.RejectedSuggestions());
  ImGui::BeginChild("suggestions", {0, 120}, true);
  for (const io::SuggestionRecord& r : s.suggestions()) {
    char text[200];
    std::snprintf(text, sizeof text, "s%lld  %s  %.1f mm  %s  score %.1f",
                  static_cast<long long>(r.id), r.category.c_str(), std::abs(r.depth_mm),
                  r.polyline
                      ? (std::to_string(static_cast<int>(r.length_m * 1000)) + " mm long").c_str()
                      : (std::to_string(static_cast<int>(r.area_m2 * 1e4)) + " cm2").c_str(),
                  r.score);
    const bool current = s.suggestion == r.id;
    if (ImGui::Selectable(text, current)) messages_.Guarded([&] { s.ShowSuggestion(r.id); });
    if (current && s.reviewing_suggestions) ImGui::SetScrollHereY();
  }
  ImGui::EndChild();
  const bool deciding = s.reviewing_suggestions && s.suggestion && !suggest_.running();
  if (ImGui::Button("< (Up)")) messages_.Guarded([&] { s.StepSuggestion(-1); });
  ImGui::SameLine();
  if (ImGui::Button("(Down) >")) messages_.Guarded([&] { s.StepSuggestion(1); });
  if (deciding) {
    if (ImGui::Button("Accept (Enter)")) messages_.Guarded([&] { s.AcceptSuggestion(); });
    ImGui::SameLine();
    if (ImGui::Button("Reject (Del)")) messages_.Guarded([&] { s.RejectSuggestion(); });
  }
}

void App::SourceImages(ReviewSession& s) {
  if (s.flight() == nullptr) {
    ImGui::TextWrapped("%s", s.FlightProblem().c_str());
    return;
  }
  if (s.views().empty()) {
    ImGui::TextWrapped(s.inspected() ? "No image saw this point."
                                     : "Right-click the wall (or select a defect) for the "
                                       "images that saw it.");
    return;
  }
  for (std::size_t k = 0; k < s.views().size(); ++k) {
    const SourceView& v = s.views()[k];
    char text[200];
    std::snprintf(text, sizeof text, "%s frame %zu  %.1f deg  %.2f m",
                  s.flight()->cameras[v.camera].calibration.name.c_str(), v.frame, v.angle_deg,
                  v.distance_m);
    if (ImGui::Selectable(text, shown_view_ == k)) shown_view_ = k;
  }
  if (shown_view_ >= s.views().size()) shown_view_ = 0;
  const SourceView& v = s.views()[shown_view_];
  if (shown_path_ != v.path) {
    ReleaseTexture(renderer_.get(), shown_image_);
    shown_path_ = v.path;
    cv::Mat image = cv::imread(v.path, cv::IMREAD_COLOR);
    if (image.empty()) {
      messages_.Add(v.path + ": cannot read the image");
    } else {
      shown_scale_ = std::min(1.0, 310.0 / image.cols);
      cv::resize(image, image, {}, shown_scale_, shown_scale_, cv::INTER_AREA);
      shown_image_ = UploadTexture(*renderer_, image);
    }
  }
  if (shown_image_.id != 0) {
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(shown_image_.id)),
                 {static_cast<float>(shown_image_.width), static_cast<float>(shown_image_.height)});
    const ImVec2 p{origin.x + static_cast<float>(v.pixel.x() * shown_scale_),
                   origin.y + static_cast<float>(v.pixel.y() * shown_scale_)};
    ImGui::GetWindowDrawList()->AddCircle(p, 8, kSelectedColour, 0, 2);
  }
  ImGui::TextWrapped("%s", v.path.c_str());
  if (s.selected && ImGui::Button("Use as inspection view"))
    messages_.Guarded([&] { s.ChooseView(shown_view_); });
}

// Read from the database once a second, not every frame: a running dense
// job updates it meanwhile.
void App::Jobs(ReviewSession& s) {
  if (jobs_read_ == Clock::time_point() || Clock::now() - jobs_read_ > std::chrono::seconds(1)) {
    jobs_read_ = Clock::now();
    messages_.Guarded([&] { jobs_ = s.db().Jobs(); });
  }
  for (const io::JobRecord& j : jobs_)
    ImGui::Text("job %lld: %s %s", static_cast<long long>(j.id), j.kind.c_str(), j.status.c_str());
}

}  // namespace flue::review
