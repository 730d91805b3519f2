// flue-review's app, its --script side: the commands ScriptReader parses run
// through the same calls as the mouse and the panels, between frames; the
// pan benchmark and screenshots.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#define GLFW_INCLUDE_NONE  // the key codes only; GL comes through flue's loader
#include <GLFW/glfw3.h>

#include "app/review/review_app.h"
#include "io/stopwatch.h"

namespace flue::review {

bool App::ScriptHasMore() const {
  return (script_ && !script_->done()) || wait_frames_ != 0 || bench_frames_left_ != 0 ||
         !screenshot_.empty() || wait_for_suggest_;
}

// Runs script lines until one needs frames drawn first.
void App::RunScript() {
  while (script_ && wait_frames_ == 0 && bench_frames_left_ == 0 && screenshot_.empty() &&
         !wait_for_suggest_ && !script_->done() && !quit_) {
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
void App::StopScript(const std::string& text) {
  std::cerr << "flue-review: " << text << "\n";
  exit_code_ = 2;
  quit_ = true;
}

ReviewSession& App::Session() {
  if (!session_) throw InputError("no project is open (" + open_error_ + ")");
  return *session_;
}

void App::Execute(const ScriptCommand& c) {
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
    case V::kSuggestion:
      if (!Session().StepSuggestion(c.Arg<std::string>(0) == "next" ? 1 : -1))
        throw InputError("no open suggestion (run `flue defects suggest` on the project)");
      break;
    case V::kFindSuggestions:  // as the button, and the script waits for it
      if (!suggest_.Start(Session().project_path()))
        throw InputError("a suggestion run is going already");
      wait_for_suggest_ = true;
      break;
    case V::kKey: {  // pressed for one frame, released for the next
      const std::string& k = c.Arg<std::string>(0);
      key_down_ = k == "enter"    ? GLFW_KEY_ENTER
                  : k == "delete" ? GLFW_KEY_DELETE
                  : k == "up"     ? GLFW_KEY_UP
                  : k == "down"   ? GLFW_KEY_DOWN
                  : k == "left"   ? GLFW_KEY_LEFT
                  : k == "right"  ? GLFW_KEY_RIGHT
                                  : GLFW_KEY_F;
      ImGui::GetIO().KeysDown[key_down_] = true;
      wait_frames_ = 2;
      break;
    }
    case V::kView3d:
      if (on()) Session();  // the 3D view needs an open project (its wall frames the view)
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
      std::printf("reinspection order:%s, %.1f s of flight\n",
                  VisitingOrder(*missions_.plan()).c_str(), missions_.plan()->flight_time_s);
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

void App::BenchFrame(Clock::time_point start) {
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

void App::WriteScreenshot(int width, int height) {
  if (!cv::imwrite(screenshot_, renderer_->ReadPixels(width, height)))
    messages_.Add(screenshot_ + ": cannot write the screenshot");
  screenshot_.clear();
}

}  // namespace flue::review
