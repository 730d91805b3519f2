#pragma once

// flue-review's app: one review session drawn with Dear ImGui on a Platform
// (a window or headless), wiring the rooms together: tiles stream from the
// wall's Deep Zoom pyramids through a bounded TileCache, defects go to the
// project's database as they are made (ReviewSession), the MissionPanel plans
// and uploads, and --script (ScriptReader) replays a session through the same
// calls as the mouse, for tests, demos and benchmarks.

#include <chrono>
#include <cstddef>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <imgui.h>

#include "app/review/gui_renderer.h"
#include "app/review/message_log.h"
#include "app/review/mission_panel.h"
#include "app/review/platform.h"
#include "app/review/review_scene.h"
#include "app/review/review_session.h"
#include "app/review/script.h"
#include "app/review/suggest_runner.h"
#include "app/review/tile_cache.h"
#include "io/project_db.h"

namespace flue::review {

struct AppOptions {
  std::string project;            // the project database
  std::string script;             // --script FILE; empty: interactive
  std::size_t cache_tiles = 512;  // tile textures kept (LRU)
  int loads_per_frame = 24;       // tiles decoded per frame while panning
};

class App {
 public:
  // Opens the project; one that cannot be opened is shown in the window (and
  // makes the exit code 2), so the operator can open another.
  explicit App(AppOptions options);
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // Frames until the window closes or the script quits (headless: until the
  // script ends). Returns the exit code: 0, or 2 for a project that did not
  // open or a script's error (its FILE:LINE on stderr). The platform's GL
  // context must stay current throughout.
  int Run(Platform& platform);

 private:
  using Clock = std::chrono::steady_clock;

  void Open(const std::string& path);
  void Frame(Platform& platform);
  // input and drawing (review_app.cc)
  void HandleInput();
  void DrawLayer(ImDrawList* draw, const io::DeepZoomInfo& dzi, float opacity, int& budget);
  void DrawTile(ImDrawList* draw, const Texture& tex, const TileDraw& t, ImU32 tint) const;
  bool EnsureScene();
  void DrawWall();
  void DrawPanels();
  void DefectList(ReviewSession& s);
  void SuggestionList(ReviewSession& s);
  void SourceImages(ReviewSession& s);
  void Jobs(ReviewSession& s);
  // script (review_app_script.cc)
  bool ScriptHasMore() const;  // lines or frames it waits for
  void RunScript();
  void StopScript(const std::string& text);
  ReviewSession& Session();
  void Execute(const ScriptCommand& c);
  void BenchFrame(Clock::time_point start);
  void WriteScreenshot(int width, int height);

  AppOptions o_;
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
  SuggestRunner suggest_;          // "Find suggestions"
  bool wait_for_suggest_ = false;  // the script's find-suggestions waits for it
  void PollSuggest();
  // script
  std::optional<ScriptReader> script_;
  int wait_frames_ = 0;
  int key_down_ = -1;  // a key the script pressed, released after one frame
  std::string screenshot_;
  bool quit_ = false;
  int exit_code_ = 0;
  int bench_frames_ = 0, bench_frames_left_ = 0;
  Eigen::Vector2d bench_step_{0, 0};
  std::vector<double> bench_times_;
  std::size_t bench_loads_ = 0;
};

}  // namespace flue::review
