// flue-review PROJECT: the operator's review of an unwrapped chimney wall
// (GLFW + Dear ImGui + OpenGL). Tiles stream from the wall's Deep Zoom
// pyramids through a bounded texture cache; defects go to the project's
// database as they are made. --script replays a session (the same actions as
// the mouse) for tests, demos and benchmarks.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>

#include <CLI/CLI.hpp>
#define GLFW_INCLUDE_NONE  // GL comes through flue's loader (gui_renderer)
#include <GLFW/glfw3.h>    // the F key's code, which ImGui's GLFW backend maps keys by
#include <imgui.h>
#include <imgui_stdlib.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/review/gui_renderer.h"
#include "app/review/message_log.h"
#include "app/review/mission_panel.h"
#include "app/review/platform.h"
#include "app/review/review_scene.h"
#include "app/review/review_session.h"
#include "app/review/script.h"
#include "app/review/tile_cache.h"
#include "io/error.h"
#include "io/mesh.h"
#include "io/stopwatch.h"
#include "planning/reinspection.h"

namespace flue::review {
namespace {

using Clock = std::chrono::steady_clock;

ImU32 SeverityColour(int severity) {
  static const ImU32 colours[] = {IM_COL32(60, 200, 60, 255), IM_COL32(160, 220, 40, 255),
                                  IM_COL32(250, 200, 0, 255), IM_COL32(255, 120, 0, 255),
                                  IM_COL32(255, 30, 30, 255)};
  return colours[std::clamp(severity, 1, 5) - 1];
}
constexpr ImU32 kSelected = IM_COL32(0, 200, 255, 255);

// A round step of at least `min` from 1, 2, 5 x 10^k.
double NiceStep(double min) {
  const double base = std::pow(10, std::floor(std::log10(min)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * base >= min) return m * base;
  return 10 * base;
}

ImVec2 Im(const Eigen::Vector2d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y())};
}

struct Options {
  std::string project;
  std::string script;
  int width = 1280, height = 800;
  std::size_t cache_tiles = 512;
  int loads_per_frame = 24;
  bool offscreen = false;
};

class App {
 public:
  explicit App(Options o) : o_(std::move(o)), cache_(o_.cache_tiles) { Open(o_.project); }
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  int Run(Platform& platform) {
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
          scene_->Draw(orbit_.ClipFromWorld(static_cast<double>(fb.x()) / std::max(1, fb.y())),
                       fb.x(), fb.y());
        });
      renderer_->Render(ImGui::GetDrawData(), fb.x(), fb.y());
      if (!screenshot_.empty()) WriteScreenshot(fb.x(), fb.y());
      platform.Present();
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

 private:
  void Open(const std::string& path) {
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

  // --- input -------------------------------------------------------------
  void HandleInput() {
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
    if (!io.WantCaptureKeyboard) {
      if (io.KeyCtrl && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Z)))
        messages_.Guarded([&] { s.Undo(); });
      if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Delete)))
        messages_.Guarded([&] { s.RemoveSelected(); });
      if (ImGui::IsKeyPressed(GLFW_KEY_F)) s.view.Fit({s.wall().width_px, s.wall().height_px});
    }
  }

  // --- the wall ------------------------------------------------------------
  void DrawLayer(ImDrawList* draw, const DeepZoomInfo& dzi, float opacity, int& budget) {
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

  void DrawTile(ImDrawList* draw, const Texture& tex, const TileDraw& t, ImU32 tint) const {
    const Viewport& view = session_->view;
    draw->AddImage(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(tex.id)),
                   Im(view.ScreenAt(t.image_rect.min())), Im(view.ScreenAt(t.image_rect.max())),
                   {0, 0}, {1, 1}, tint);
  }

  void DrawGrid(ImDrawList* draw) {
    const ReviewSession& s = *session_;
    const WallGrid& w = s.wall();
    const double px_per_m = s.view.zoom / w.MetresPerPx();
    const Eigen::Vector2d top_left = w.UvAt(s.view.ImageAt({0, 0}));
    const Eigen::Vector2d bottom_right = w.UvAt(s.view.ImageAt(s.view.screen_px));
    const ImU32 line = IM_COL32(255, 255, 255, 70), label = IM_COL32(255, 255, 255, 200);
    // Heights.
    const double dv = NiceStep(90 / px_per_m);
    for (double v = std::ceil(bottom_right.y() / dv) * dv; v <= top_left.y(); v += dv) {
      const double y = s.view.ScreenAt(w.ImageAt({0, v})).y();
      draw->AddLine({0, static_cast<float>(y)},
                    {static_cast<float>(s.view.screen_px.x()), static_cast<float>(y)}, line);
      char text[32];
      std::snprintf(text, sizeof text, "%.*f m", dv < 1 ? 2 : 0, std::abs(v) < 1e-9 ? 0.0 : v);
      draw->AddText({4, static_cast<float>(y) - 14}, label, text);
    }
    // Angles, at the radius of the view's middle height.
    const double v_mid = (top_left.y() + bottom_right.y()) / 2;
    const double r = w.axis.RadiusAt(v_mid);
    const double deg_px = px_per_m * r * M_PI / 180;
    double dt = NiceStep(120 / deg_px);
    if (dt > 90) dt = 90;
    for (double t = std::ceil(top_left.x() / r * 180 / M_PI / dt) * dt;
         t * M_PI / 180 * r <= bottom_right.x(); t += dt) {
      const double x = s.view.ScreenAt(w.ImageAt({t * M_PI / 180 * r, v_mid})).x();
      draw->AddLine({static_cast<float>(x), 0},
                    {static_cast<float>(x), static_cast<float>(s.view.screen_px.y())}, line);
      char text[32];
      std::snprintf(text, sizeof text, "%.0f deg", std::fmod(t, 360.0));
      draw->AddText({static_cast<float>(x) + 3, 22}, label, text);
    }
    // Scale bar.
    const double bar_m = NiceStep(80 / px_per_m);
    const float bar_px = static_cast<float>(bar_m * px_per_m);
    const float y = static_cast<float>(s.view.screen_px.y()) - 40;
    draw->AddRectFilled({16, y - 4}, {16 + bar_px, y + 4}, IM_COL32(255, 255, 255, 230));
    char text[32];
    if (bar_m < 1)
      std::snprintf(text, sizeof text, "%.0f mm", bar_m * 1000);
    else
      std::snprintf(text, sizeof text, "%.0f m", bar_m);
    draw->AddText({16, y - 22}, IM_COL32(255, 255, 255, 255), text);
  }

  void DrawDefects(ImDrawList* draw) {
    const ReviewSession& s = *session_;
    for (const io::DefectRecord& d : s.defects()) {
      const bool selected = s.selected == d.id;
      const ImU32 colour = selected ? kSelected : SeverityColour(d.severity);
      const Eigen::Vector2d c = s.view.ScreenAt(s.DefectImagePx(d));
      if (d.IsBox()) {
        const Eigen::Vector2d half =
            Eigen::Vector2d(d.width_m, d.height_m) / s.wall().MetresPerPx() * s.view.zoom / 2;
        draw->AddRect(Im(c - half), Im(c + half), colour, 0, 0, selected ? 3.f : 2.f);
      }
      draw->AddCircleFilled(Im(c), 5, colour);
      draw->AddCircle(Im(c), 10, colour, 0, selected ? 3.f : 2.f);
      draw->AddText(Im(c + Eigen::Vector2d(12, -7)), colour, std::to_string(d.id).c_str());
    }
    if (missions_.plan()) {  // the visiting order on the wall
      std::vector<ImVec2> path;
      for (const plan::InspectionPose& p : missions_.plan()->poses)
        for (const io::DefectRecord& d : s.defects())
          if (d.id == p.defect_id) path.push_back(Im(s.view.ScreenAt(s.DefectImagePx(d))));
      for (std::size_t i = 0; i + 1 < path.size(); ++i)
        draw->AddLine(path[i], path[i + 1], IM_COL32(255, 255, 255, 160), 1.5f);
      for (std::size_t i = 0; i < path.size(); ++i)
        draw->AddText({path[i].x + 12, path[i].y + 4}, IM_COL32(255, 255, 255, 220),
                      ("#" + std::to_string(i + 1)).c_str());
    }
    if (s.inspected()) {
      const ImVec2 p = Im(s.view.ScreenAt(*s.inspected()));
      draw->AddLine({p.x - 8, p.y}, {p.x + 8, p.y}, kSelected, 2);
      draw->AddLine({p.x, p.y - 8}, {p.x, p.y + 8}, kSelected, 2);
    }
    if (drag_start_ && s.mode == MarkMode::kBox && cursor_)
      draw->AddRect(Im(*drag_start_), Im(*cursor_), SeverityColour(s.form.severity), 0, 0, 1.5f);
  }

  // Loads the project's mesh into the 3D view once; false (and a message)
  // when there is none or it cannot be read.
  bool EnsureScene() {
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
        double cell = 0;
        const io::Mesh mesh = io::ReadPly(s.mesh_path());
        const io::Mesh preview = PreviewMesh(mesh, 400000, &cell);
        auto scene = std::make_unique<Scene3d>(
            [this](const char* name) { return platform_->ProcAddress(name); });
        scene->SetMesh(preview);
        scene_ = std::move(scene);
        char text[200];
        if (cell > 0)
          std::snprintf(text, sizeof text,
                        "3D view: %zu of %zu faces (vertices clustered in %.0f mm)",
                        preview.faces.size(), mesh.faces.size(), cell * 1000);
        else
          std::snprintf(text, sizeof text, "3D view: all %zu faces", mesh.faces.size());
        messages_.Add(text);
      } catch (const std::exception& e) {
        messages_.Add(std::string("3D view: ") + e.what());
      }
    }
    return scene_ != nullptr;
  }

  void Draw3dOverlay(ImDrawList* draw) {
    const ReviewSession& s = *session_;
    const Eigen::Vector2d screen = s.view.screen_px;
    const auto at = [&](const Eigen::Vector3d& p) { return orbit_.ScreenAt(p, screen); };
    for (std::size_t i = 0; i + 1 < trajectory_.size(); ++i) {
      const auto a = at(trajectory_[i]), b = at(trajectory_[i + 1]);
      if (a && b) draw->AddLine(Im(*a), Im(*b), IM_COL32(120, 180, 255, 140));
    }
    if (missions_.plan()) {
      const Eigen::Isometry3d world_from_chimney = s.wall().axis.ChimneyFromWorld().inverse();
      std::optional<Eigen::Vector2d> last;
      for (const plan::InspectionPose& p : missions_.plan()->poses) {
        const auto q = at(world_from_chimney * p.position_m);
        if (q && last) draw->AddLine(Im(*last), Im(*q), IM_COL32(255, 255, 255, 220), 2);
        if (q) draw->AddCircle(Im(*q), 4, IM_COL32(255, 255, 255, 220));
        last = q;
      }
    }
    for (const io::DefectRecord& d : s.defects()) {
      const auto q = at(s.wall().WorldPoint({d.u_m, d.v_m}));
      if (!q) continue;
      const ImU32 colour = s.selected == d.id ? kSelected : SeverityColour(d.severity);
      draw->AddCircleFilled(Im(*q), 5, colour);
      draw->AddCircle(Im(*q), 10, colour, 0, 2);
      draw->AddText(Im(*q + Eigen::Vector2d(12, -7)), colour, std::to_string(d.id).c_str());
    }
  }

  void DrawWall() {
    ImDrawList* draw = ImGui::GetBackgroundDrawList();
    if (!session_) return;
    if (view3d_) {
      EnsureScene();
      Draw3dOverlay(draw);
      return;
    }
    int budget = o_.loads_per_frame;
    if (session_->colour()) DrawLayer(draw, *session_->colour(), session_->colour_opacity, budget);
    if (session_->deviation())
      DrawLayer(draw, *session_->deviation(), session_->deviation_opacity, budget);
    if (session_->show_grid) DrawGrid(draw);
    DrawDefects(draw);
  }

  // --- panels --------------------------------------------------------------
  void DrawPanels() {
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
    const WallGrid& w = s.wall();
    // Status bar: the cursor's place on the wall.
    ImGui::SetNextWindowPos({0, 0}, ImGuiCond_Always);
    ImGui::SetNextWindowSize({static_cast<float>(s.view.screen_px.x()), 0}, ImGuiCond_Always);
    ImGui::Begin("status", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoInputs |
                     ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoSavedSettings);
    if (cursor_) {
      const Eigen::Vector2d uv = w.UvAt(s.view.ImageAt(*cursor_));
      ImGui::Text("u %.3f m   v %.3f m   theta %.1f deg   height %.3f m   %.2f mm/screen px",
                  uv.x(), uv.y(), w.ThetaDeg(uv), uv.y(), w.mm_per_px / s.view.zoom);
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
    if (ImGui::CollapsingHeader("Defects", ImGuiTreeNodeFlags_DefaultOpen)) DefectList(s);
    if (ImGui::CollapsingHeader("Source images", ImGuiTreeNodeFlags_DefaultOpen)) SourceImages(s);
    if (ImGui::CollapsingHeader("Reinspection mission")) missions_.Draw(s, filter_);
    if (ImGui::CollapsingHeader("Jobs")) Jobs(s);
    if (!messages_.recent().empty() &&
        ImGui::CollapsingHeader("Messages", ImGuiTreeNodeFlags_DefaultOpen))
      for (const std::string& m : messages_.recent()) ImGui::TextWrapped("%s", m.c_str());
    ImGui::End();
  }

  static void CategoryCombo(const char* label, std::string& category) {
    if (ImGui::BeginCombo(label, category.c_str())) {
      for (const std::string& c : io::DefectCategories())
        if (ImGui::Selectable(c.c_str(), c == category)) category = c;
      ImGui::EndCombo();
    }
  }

  void DefectList(ReviewSession& s) {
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

  void SourceImages(ReviewSession& s) {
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
      ImGui::Image(
          reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(shown_image_.id)),
          {static_cast<float>(shown_image_.width), static_cast<float>(shown_image_.height)});
      const ImVec2 p{origin.x + static_cast<float>(v.pixel.x() * shown_scale_),
                     origin.y + static_cast<float>(v.pixel.y() * shown_scale_)};
      ImGui::GetWindowDrawList()->AddCircle(p, 8, kSelected, 0, 2);
    }
    ImGui::TextWrapped("%s", v.path.c_str());
    if (s.selected && ImGui::Button("Use as inspection view"))
      messages_.Guarded([&] { s.ChooseView(shown_view_); });
  }

  // Read from the database once a second, not every frame: a running dense
  // job updates it meanwhile.
  void Jobs(ReviewSession& s) {
    if (jobs_read_ == Clock::time_point() || Clock::now() - jobs_read_ > std::chrono::seconds(1)) {
      jobs_read_ = Clock::now();
      messages_.Guarded([&] { jobs_ = s.db().Jobs(); });
    }
    for (const io::JobRecord& j : jobs_)
      ImGui::Text("job %lld: %s %s", static_cast<long long>(j.id), j.kind.c_str(),
                  j.status.c_str());
  }

  // --- script --------------------------------------------------------------
  bool ScriptHasMore() const {
    return (script_ && !script_->done()) || wait_frames_ != 0 || bench_frames_left_ != 0 ||
           !screenshot_.empty();
  }

  // Runs script lines until one needs frames drawn first.
  void RunScript() {
    while (script_ && wait_frames_ == 0 && bench_frames_left_ == 0 && screenshot_.empty() &&
           !script_->done() && !quit_) {
      try {
        if (const std::optional<ScriptCommand> c = script_->Next()) Execute(*c);
      } catch (const ScriptError& e) {  // the line itself, already placed
        StopScript(e.what());
      } catch (const std::exception& e) {
        StopScript(script_->Where() + ": " + e.what());
      }
    }
  }

  // A script's error ends the session: the rest of the script assumed the line
  // worked.
  void StopScript(const std::string& text) {
    std::cerr << "flue-review: " << text << "\n";
    exit_code_ = 2;
    quit_ = true;
  }

  ReviewSession& Session() {
    if (!session_) throw InputError("no project is open (" + open_error_ + ")");
    return *session_;
  }

  void Execute(const ScriptCommand& c) {
    using V = ScriptVerb;
    const auto on = [&c] { return c.Arg<std::string>(0) == "on"; };
    switch (c.verb) {
      case V::kFit:
        Session().view.Fit({Session().wall().width_px, Session().wall().height_px});
        break;
      case V::kView: {
        ReviewSession& s = Session();
        s.view.centre = s.wall().ImageAt({c.Arg<double>(0), c.Arg<double>(1)});
        s.view.zoom = s.wall().mm_per_px / c.Arg<double>(2);
        break;
      }
      case V::kPan:
        Session().view.Pan({c.Arg<double>(0), c.Arg<double>(1)});
        break;
      case V::kZoom: {
        ReviewSession& s = Session();
        s.view.ZoomAbout(s.view.screen_px / 2, c.Arg<double>(0));
        break;
      }
      case V::kLayer:  // the parser let colour or deviation through
        if (c.Arg<std::string>(0) == "colour")
          Session().colour_opacity = c.Arg<float>(1);
        else
          Session().deviation_opacity = c.Arg<float>(1);
        break;
      case V::kGrid:
        Session().show_grid = on();
        break;
      case V::kMode: {
        const std::string& m = c.Arg<std::string>(0);
        Session().mode = m == "point" ? MarkMode::kPoint
                         : m == "box" ? MarkMode::kBox
                                      : MarkMode::kPan;
        break;
      }
      case V::kCategory:
        Session().form.category = c.Arg<std::string>(0);
        break;
      case V::kSeverity:
        Session().form.severity = c.Arg<int>(0);
        break;
      case V::kNote:
        Session().form.note = c.Arg<std::string>(0);
        break;
      case V::kClick:
        Session().Click({c.Arg<double>(0), c.Arg<double>(1)});
        break;
      case V::kDrag: {
        const Eigen::Vector2d a(c.Arg<double>(0), c.Arg<double>(1));
        const Eigen::Vector2d b(c.Arg<double>(2), c.Arg<double>(3));
        ReviewSession& s = Session();
        if (s.mode == MarkMode::kBox)
          s.Box(a, b);
        else
          s.view.Pan(b - a);
        break;
      }
      case V::kInspect: {
        ReviewSession& s = Session();
        std::cout << s.Inspect(s.view.ImageAt({c.Arg<double>(0), c.Arg<double>(1)})).size()
                  << " image(s) saw it\n";
        break;
      }
      case V::kChooseImage:
        shown_view_ = c.Arg<std::size_t>(0);
        Session().ChooseView(shown_view_);
        break;
      case V::kSelect:
        Session().SelectDefect(c.Arg<std::int64_t>(0));
        break;
      case V::kRemove:
        Session().RemoveSelected();
        break;
      case V::kUndo:
        if (!Session().Undo()) throw InputError("nothing to undo");
        break;
      case V::kView3d:
        view3d_ = on();
        if (view3d_) EnsureScene();
        break;
      case V::kOrbit:
        Session();
        EnsureScene();
        orbit_.yaw_deg = c.Arg<double>(0);
        orbit_.pitch_deg = c.Arg<double>(1);
        orbit_.distance_m = c.Arg<double>(2);
        break;
      case V::kOctagonal:
        missions_.settings.octagonal = on();
        break;
      case V::kPlan: {
        missions_.Plan(Session(), filter_);
        std::string order;
        for (const plan::InspectionPose& p : missions_.plan()->poses)
          order += " " + std::to_string(p.defect_id);
        std::printf("reinspection order:%s, %.1f s of flight\n", order.c_str(),
                    missions_.plan()->flight_time_s);
        break;
      }
      case V::kExportPlan:
        missions_.Export(c.Arg<std::string>(0));
        break;
      case V::kUpload:
        missions_.settings.address = c.Arg<std::string>(0);
        missions_.Upload(true);
        break;
      case V::kExpectOpen:
        if (!session_) throw InputError("the project did not open: " + open_error_);
        break;
      case V::kFrames:
        wait_frames_ = c.Arg<int>(0);
        break;
      case V::kScreenshot:
        screenshot_ = c.Arg<std::string>(0);
        break;
      case V::kBenchPan:
        bench_frames_left_ = bench_frames_ = c.Arg<int>(0);
        bench_step_ = {c.Arg<double>(1), c.Arg<double>(2)};
        bench_times_.clear();
        bench_loads_ = cache_.loads();
        break;
      case V::kQuit:
        quit_ = true;
        break;
    }
  }

  void BenchFrame(Clock::time_point start) {
    renderer_->Finish();
    bench_times_.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    if (--bench_frames_left_ > 0) return;
    std::vector<double> t = bench_times_;
    std::sort(t.begin(), t.end());
    double sum = 0;
    for (const double x : t) sum += x;
    const double mean = sum / static_cast<double>(t.size());
    std::printf(
        "pan: %d frames, %.1f frames/s (mean %.1f ms, median %.1f ms, worst %.1f ms), %zu tiles "
        "loaded, %zu cached, peak RSS %.0f MB\n",
        bench_frames_, 1 / mean, 1000 * mean, 1000 * t[t.size() / 2], 1000 * t.back(),
        cache_.loads() - bench_loads_, cache_.size(), PeakRssMb());
    std::fflush(stdout);
  }

  void WriteScreenshot(int width, int height) {
    if (!cv::imwrite(screenshot_, renderer_->ReadPixels(width, height)))
      messages_.Add(screenshot_ + ": cannot write the screenshot");
    screenshot_.clear();
  }

  Options o_;
  Platform* platform_ = nullptr;
  std::unique_ptr<GuiRenderer> renderer_;  // before everything that holds GL objects
  std::unique_ptr<ReviewSession> session_;
  std::string open_error_, reopen_path_;
  TileCache cache_;
  std::set<std::string> reported_missing_;
  MessageLog messages_;  // before the panels that report to it
  std::optional<Eigen::Vector2d> drag_start_, cursor_;
  std::vector<io::JobRecord> jobs_;
  Clock::time_point jobs_read_;
  io::DefectFilter filter_;  // what the defect list shows, and the missions panel plans
  std::string edit_note_;
  std::size_t shown_view_ = 0;
  std::string shown_path_;
  Texture shown_image_;
  double shown_scale_ = 1;
  // 3D view
  bool view3d_ = false;
  OrbitCamera orbit_;
  std::unique_ptr<Scene3d> scene_;
  bool scene_loaded_ = false;                // tried: scene_ set, or the reason in messages
  std::vector<Eigen::Vector3d> trajectory_;  // every 10th camera position, world
  MissionPanel missions_{messages_};
  // script
  std::optional<ScriptReader> script_;
  int wait_frames_ = 0;
  std::string screenshot_;
  bool quit_ = false;
  int exit_code_ = 0;
  int bench_frames_ = 0, bench_frames_left_ = 0;
  Eigen::Vector2d bench_step_{0, 0};
  std::vector<double> bench_times_;
  std::size_t bench_loads_ = 0;
};

}  // namespace
}  // namespace flue::review

int main(int argc, char** argv) {
  flue::review::Options o;
  CLI::App cli(
      "flue-review: review an unwrapped chimney wall, mark defects and see the images that saw "
      "them. Defects are saved in the project's database as they are made.\n\nMouse: drag pans "
      "(middle button always), wheel zooms, left click marks in point mode or selects, drag in "
      "box mode marks a box, right click lists the source images. Keys: Ctrl+Z undo, Del "
      "removes the selected defect, F fits the wall.",
      "flue-review");
  cli.add_option("PROJECT", o.project, "Project database (`flue project DB --wall DIR ...`)")
      ->required();
  cli.add_option("--script", o.script,
                 "Replay a session: one command per line (" + flue::review::ScriptUsage() +
                     "); lines starting with # are comments");
  std::string size = "1280x800";
  cli.add_option("--size", size, "Window size WIDTHxHEIGHT")->capture_default_str();
  cli.add_option("--cache-tiles", o.cache_tiles, "Tile textures kept")->capture_default_str();
  cli.add_flag("--offscreen", o.offscreen,
               "With --script: render headless on OSMesa, no display needed (batch mode)");
  CLI11_PARSE(cli, argc, argv);
  if (std::sscanf(size.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width <= 0 ||
      o.height <= 0) {
    std::cerr << "flue-review: --size '" << size << "': expected WIDTHxHEIGHT\n";
    return 2;
  }

  if (o.offscreen && o.script.empty()) {
    std::cerr << "flue-review: --offscreen needs --script (there is no one to click)\n";
    return 2;
  }
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini next to the user's files
  ImGui::StyleColorsDark();
  int rc = 0;
  try {
    std::unique_ptr<flue::review::Platform> platform;
    if (o.offscreen)
      platform = std::make_unique<flue::review::OffscreenPlatform>(o.width, o.height);
    else  // scripts and benchmarks run unthrottled
      platform =
          std::make_unique<flue::review::WindowPlatform>(o.width, o.height, o.script.empty());
    flue::review::App app(o);
    rc = app.Run(*platform);
  } catch (const std::exception& e) {
    std::cerr << "flue-review: " << e.what() << "\n";
    rc = 1;
  }
  ImGui::DestroyContext();
  return rc;
}
