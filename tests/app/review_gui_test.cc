// flue-review as a user starts it: under a virtual X display with Mesa, on a
// project made by the flue commands, replaying scripted sessions.

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sys/wait.h>

#include "app/review/review_model.h"
#include "io/dataset.h"
#include "io/mission.h"
#include "io/project_db.h"
#include "tests/support/fake_vehicle.h"
#include "tests/support/flight_fixture.h"

namespace flue::review {
namespace {

namespace fs = std::filesystem;
using io::testing::TempDir;

using Result = io::testing::CommandResult;
using io::testing::RunShell;

Result Flue(const std::string& args, const TempDir& temp) {
  return RunShell(std::string(FLUE_BINARY) + " " + args, temp);
}

// flue-review under Xvfb (1280x800 window) with a script; `offscreen`: on
// OSMesa with no display at all.
Result Review(const std::string& project, const std::string& script_text, const TempDir& temp,
              bool offscreen = false) {
  const std::string script = temp / "session.txt";
  io::testing::WriteFile(script, script_text);
  const std::string args = " " + project + " --size 1280x800 --script " + script;
  if (offscreen)
    return RunShell("env -u DISPLAY " + std::string(FLUE_REVIEW_BINARY) + args + " --offscreen",
                    temp);
  return RunShell(
      "xvfb-run -a -s '-screen 0 1600x1000x24 -noreset' " + std::string(FLUE_REVIEW_BINARY) + args,
      temp);
}

cv::Vec3b At(const cv::Mat& bgr, int x, int y) { return bgr.at<cv::Vec3b>(y, x); }
bool Near(const cv::Vec3b& bgr, int r, int g, int b) {
  return std::abs(bgr[2] - r) <= 12 && std::abs(bgr[1] - g) <= 12 && std::abs(bgr[0] - b) <= 12;
}

class ReviewGui : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(Flue("-q simulate --preset mockup --out " + (temp_ / "f") +
                       " --frames 6 --size 160x100 --mesh-spacing 0.05",
                   temp_)
                  .exit_code,
              0);
    ASSERT_EQ(Flue("-q unwrap " + (temp_ / "f/ground_truth/mesh.ply") + " --out " + (temp_ / "w") +
                       " --mm-per-px 10",
                   temp_)
                  .exit_code,
              0);
    db_ = temp_ / "project.db";
    const Result p =
        Flue("project " + db_ + " --wall " + (temp_ / "w") + " --flight " + (temp_ / "f") +
                 " --poses " + (temp_ / "f/ground_truth/trajectory.csv"),
             temp_);
    ASSERT_EQ(p.exit_code, 0) << p.err;
  }
  TempDir temp_;
  std::string db_;
};

// A defect added by command shows at its pixel; one added by a scripted
// click lands in the database at the clicked wall point and is drawn there.
TEST_F(ReviewGui, ScriptedSessionAddsADefectAndDrawsTheMarkers) {
  // Centre the view on (3.0, 2.0) m at 2 mm per screen pixel (zoom 5): a wall
  // point (du, dv) metres away is drawn 500 * (du, -dv) pixels from the centre.
  ASSERT_EQ(Flue("defects add " + db_ + " --u 3.2 --v 1.9 --severity 5 --category spalling", temp_)
                .exit_code,
            0);
  const Result r = Review(db_,
                          "expect-open\n"
                          "view 3.0 2.0 2\n"
                          "grid off\n"
                          "frames 2\n"
                          "screenshot " +
                              (temp_ / "before.png") +
                              "\n"
                              "mode point\n"
                              "category crack\n"
                              "severity 2\n"
                              "note seen in the script\n"
                              "click 640 400\n"
                              "frames 2\n"
                              "screenshot " +
                              (temp_ / "after.png") +
                              "\n"
                              "quit\n",
                          temp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::ProjectDatabase db(db_);
  const std::vector<io::DefectRecord> d = db.Defects();
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[1].category, "crack");
  EXPECT_EQ(d[1].severity, 2);
  EXPECT_EQ(d[1].note, "seen in the script");
  const io::WallImageGrid wall = io::ReadWallFile(temp_ / "w");
  // The window's centre pixel (640, 400) covers image pixel centre +- 0.1 px.
  EXPECT_NEAR(d[1].u_m, 3.0, 0.002);
  EXPECT_NEAR(d[1].v_m, 2.0, 0.002);
  EXPECT_FALSE(d[1].IsBox());

  const cv::Mat before = cv::imread(temp_ / "before.png"), after = cv::imread(temp_ / "after.png");
  ASSERT_EQ(before.cols, 1280);
  ASSERT_EQ(before.rows, 800);
  // Severity 5 is red: the command's defect at (640 + 100, 400 + 50).
  EXPECT_TRUE(Near(At(before, 740, 450), 255, 30, 30)) << At(before, 740, 450);
  EXPECT_FALSE(Near(At(before, 770, 450), 255, 30, 30));  // a marker, not a red wall
  EXPECT_FALSE(Near(At(before, 640, 400), 0, 200, 255));
  // The new defect is selected (cyan) at the centre; the other stays red.
  EXPECT_TRUE(Near(At(after, 640, 400), 0, 200, 255)) << At(after, 640, 400);
  EXPECT_TRUE(Near(At(after, 740, 450), 255, 30, 30));
}

// Suggestions reviewed as an operator does, with the keys: the arrows step
// through them by score, the view jumps to each and draws it; Enter accepts
// (a defect with the guessed category and severity), Delete rejects (kept),
// undo reopens.
TEST_F(ReviewGui, SuggestionsAreAcceptedAndRejectedWithTheKeys) {
  std::int64_t a = 0, b = 0, c = 0, d = 0;
  {
    io::ProjectDatabase db(db_);
    const auto add = [&](const std::string& category, double u, double v, double w, double h,
                         double score, double depth_mm, bool polyline) {
      io::SuggestionRecord r;
      r.category = category;
      r.score = score;
      r.depth_mm = depth_mm;
      r.sigmas = 8;
      r.area_m2 = polyline ? 0 : w * h;
      r.length_m = polyline ? std::hypot(w, h) : 0;
      r.polyline = polyline;
      r.u_min_m = u - w / 2, r.u_max_m = u + w / 2, r.v_min_m = v - h / 2, r.v_max_m = v + h / 2;
      if (polyline)
        r.shape_uv = {{r.u_min_m, r.v_max_m}, {u, v}, {r.u_max_m, r.v_min_m}};
      else
        r.shape_uv = {{r.u_min_m, r.v_min_m},
                      {r.u_max_m, r.v_min_m},
                      {r.u_max_m, r.v_max_m},
                      {r.u_min_m, r.v_max_m}};
      return db.AddSuggestion(r);
    };
    a = add("missing_brick", 1.0, 1.5, 0.24, 0.08, 90, 30, false);
    b = add("crack", 2.0, 2.0, 0.4, 0.3, 60, 3, true);
    c = add("spalling", 3.0, 2.5, 0.2, 0.2, 40, 12, false);
    d = add("crack", 3.5, 1.0, 0.1, 0.1, 10, 2, true);
  }
  const Result r = Review(db_,
                          "expect-open\n"
                          "grid off\n"
                          "suggestion next\n"  // the best: a
                          "key down\n"         // b
                          "key up\n"           // a again
                          "frames 2\n"
                          "screenshot " +
                              (temp_ / "a.png") +
                              "\n"
                              "key enter\n"   // a accepted, b shown
                              "key delete\n"  // b rejected, c shown
                              "undo\n"        // b open again, shown
                              "key delete\n"  // b rejected
                              "key enter\n"   // c accepted, d shown
                              "frames 2\n"
                              "screenshot " +
                              (temp_ / "d.png") + "\nquit\n",
                          temp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::ProjectDatabase db(db_);
  EXPECT_EQ(db.Suggestion(a).status, "accepted");
  EXPECT_EQ(db.Suggestion(b).status, "rejected");
  EXPECT_EQ(db.Suggestion(c).status, "accepted");
  EXPECT_EQ(db.Suggestion(d).status, "open");
  const std::vector<io::DefectRecord> defects = db.Defects();
  ASSERT_EQ(defects.size(), 2u);
  EXPECT_EQ(defects[0].id, db.Suggestion(a).defect_id);
  EXPECT_EQ(defects[0].category, "missing_brick");
  EXPECT_EQ(defects[0].severity, 4);  // the guess for one missing brick
  EXPECT_NEAR(defects[0].u_m, 1.0, 1e-9);
  EXPECT_NEAR(defects[0].width_m, 0.24, 1e-9);
  EXPECT_EQ(defects[1].category, "spalling");
  EXPECT_EQ(defects[1].severity, 3);  // 12 mm deep
  // The view on `a`: zoomed in 4x, its outline (96 x 32 screen pixels) in the
  // review colour around the window's centre; on `d` at the end, its line.
  const auto magenta = [](const cv::Mat& image) {
    int n = 0;
    for (int y = 360; y < 440; ++y)
      for (int x = 560; x < 720; ++x) n += Near(At(image, x, y), 255, 0, 255);
    return n;
  };
  const cv::Mat on_a = cv::imread(temp_ / "a.png"), on_d = cv::imread(temp_ / "d.png");
  ASSERT_FALSE(on_a.empty());
  ASSERT_FALSE(on_d.empty());
  EXPECT_GT(magenta(on_a), 300);  // two 96 px edges, two 32 px edges, 3 px wide
  EXPECT_TRUE(Near(At(on_a, 640, 384), 255, 0, 255)) << At(on_a, 640, 384);
  EXPECT_FALSE(Near(At(on_a, 640, 400), 255, 0, 255));  // an outline, the wall inside
  EXPECT_GT(magenta(on_d), 20);                         // d's crack line through the centre
  // (the centre itself holds the inspected point's cross)
  EXPECT_TRUE(Near(At(on_d, 652, 412), 255, 0, 255)) << At(on_d, 652, 412);
}

// "Find suggestions" runs the pipeline of `flue defects suggest` on the
// project's wall in the background: the same suggestions as the command's,
// then reviewed in the window.
TEST_F(ReviewGui, FindSuggestionsRunsTheCommandsPipelineInTheBackground) {
  const std::string copy = temp_ / "cli.db";
  fs::copy_file(db_, copy);
  const Result cli = Flue("-q defects suggest " + copy, temp_);
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  const Result r = Review(db_,
                          "expect-open\n"
                          "find-suggestions\n"
                          "suggestion next\n"
                          "key enter\n"
                          "quit\n",
                          temp_, /*offscreen=*/true);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<io::SuggestionRecord> by_cli = io::ProjectDatabase(copy).Suggestions();
  const io::ProjectDatabase db(db_);
  const std::vector<io::SuggestionRecord> by_gui = db.Suggestions();
  ASSERT_GE(by_cli.size(), 2u) << "the mock-up's wall has missing bricks and spalls";
  ASSERT_EQ(by_gui.size(), by_cli.size());
  for (std::size_t i = 0; i < by_cli.size(); ++i) {
    EXPECT_EQ(by_gui[i].category, by_cli[i].category);
    EXPECT_NEAR(by_gui[i].u_min_m, by_cli[i].u_min_m, 1e-9);
    EXPECT_NEAR(by_gui[i].v_max_m, by_cli[i].v_max_m, 1e-9);
  }
  EXPECT_EQ(by_gui[0].status, "accepted");  // the best, by Enter
  EXPECT_EQ(db.Defects().size(), 1u);
  EXPECT_EQ(db.Suggestions("open").size(), by_cli.size() - 1);
}

// Undo and remove go to the database at once; a missing tile is reported and
// drawn grey while the rest of the wall keeps working.
TEST_F(ReviewGui, UndoRemoveAndAMissingTile) {
  const io::DeepZoomInfo dzi = io::ReadDeepZoomInfo(temp_ / "w/colour.dzi");
  const std::string tile = dzi.TilePath(dzi.max_level, 1, 1);
  ASSERT_TRUE(fs::remove(tile)) << tile;
  const Result r = Review(db_,
                          "fit\n"
                          "zoom 4\n"
                          "mode point\n"
                          "click 300 300\n"
                          "click 350 300\n"
                          "undo\n"
                          "mode pan\n"
                          "view 3.0 2.0 10\n"
                          "mode box\n"
                          "drag 600 350 700 450\n"
                          "select 1\n"
                          "remove\n"
                          "view 3.8 3.4 10\n"
                          "frames 3\n"
                          "quit\n",
                          temp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::ProjectDatabase db(db_);
  const std::vector<io::DefectRecord> d = db.Defects(true);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_TRUE(d[0].removed);  // removed
  EXPECT_TRUE(d[1].removed);  // undone
  EXPECT_FALSE(d[2].removed);
  EXPECT_TRUE(d[2].IsBox());  // 100 px at 10 mm/px: 1 m square
  EXPECT_NEAR(d[2].width_m, 1.0, 1e-6);
  EXPECT_NEAR(d[2].height_m, 1.0, 1e-6);
  EXPECT_NEAR(d[2].u_m, 3.1, 1e-6);  // centred at x 650, 10 px right of the centre
  EXPECT_NEAR(d[2].v_m, 2.0, 1e-6);
  EXPECT_NE(r.err.find("missing tile: " + tile), std::string::npos) << r.err;
}

// The paper's way to a reinspection pose: select a defect, pick the image
// that shows it best; that image's pose is flown.
TEST_F(ReviewGui, TheChosenImageDefinesTheInspectionPose) {
  io::DatasetOptions o;
  o.root = temp_ / "f";
  o.poses_path = temp_ / "f/ground_truth/trajectory.csv";
  const io::Dataset flight = io::LoadDataset(o);
  const Eigen::Isometry3d world_from_cam = flight.BodyPoseAtFrame(0, 3).world_from_body *
                                           flight.cameras[0].calibration.cam_from_body.inverse();
  // Where frame 3's optical axis meets the wall, in the wall's (u, v).
  const io::WallImageGrid wall = io::ReadWallFile(temp_ / "w");
  const Eigen::Isometry3d chimney_from_world = wall.axis.ChimneyFromWorld();
  Eigen::Vector3d p = chimney_from_world * world_from_cam.translation();
  const Eigen::Vector3d ray = chimney_from_world.linear() * world_from_cam.linear().col(2);
  while (p.head<2>().norm() < wall.axis.RadiusAt(p.z())) p += 0.001 * ray;
  double theta = std::atan2(p.y(), p.x());
  if (theta < 0) theta += 2 * M_PI;
  const double u = theta * wall.axis.RadiusAt(p.z()), v = p.z();
  ASSERT_EQ(
      Flue("defects add " + db_ + " --u " + std::to_string(u) + " --v " + std::to_string(v), temp_)
          .exit_code,
      0);
  const Result r = Review(db_, "select 1\ninspect 640 400\nchoose-image 0\nquit\n", temp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("image(s) saw it"), std::string::npos) << r.out;
  const io::DefectRecord d = io::ProjectDatabase(db_).Defect(1);
  EXPECT_EQ(d.image.rfind("mav0/cam", 0), 0u) << d.image;  // relative to the flight
  ASSERT_TRUE(d.view_pose);
  // The best view is frame 3 or a neighbour: the vehicle within a step of it.
  const Eigen::Vector3d body =
      chimney_from_world * flight.BodyPoseAtFrame(0, 3).world_from_body.translation();
  EXPECT_LT(
      (Eigen::Vector3d((*d.view_pose)[0], (*d.view_pose)[1], (*d.view_pose)[2]) - body).norm(),
      0.35);
  EXPECT_LT(std::abs(std::remainder((*d.view_pose)[3] - std::atan2(ray.y(), ray.x()), 2 * M_PI)),
            0.2);
  // Exported and planned: the plan flies that pose.
  ASSERT_EQ(Flue("defects export " + db_ + " --out " + (temp_ / "d.json"), temp_).exit_code, 0);
  const Result plan = Flue("-q plan reinspect " + (temp_ / "d.json") + " --out " + (temp_ / "r") +
                               " --octagonal --inradius-bottom 1.8 --inradius-top 1.8 --height 4.4"
                               " --margin 0.4 --start 0,0,0.5",
                           temp_);
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  const auto j = nlohmann::json::parse(io::testing::ReadFile(temp_ / "r/reinspection.json"));
  ASSERT_EQ(j["poses"].size(), 1u);
  EXPECT_NEAR(j["poses"][0]["position_m"][0].get<double>(), (*d.view_pose)[0], 1e-9);
  EXPECT_NEAR(j["poses"][0]["yaw_rad"].get<double>(), (*d.view_pose)[3], 1e-9);
}

// The missions panel: the shown defects planned on the wall's chimney,
// exported, and uploaded to a (fake, node-mavlink) vehicle, which stores the
// exported plan's items; a vehicle that does not answer is named.
TEST_F(ReviewGui, ReinspectionIsPlannedExportedAndUploaded) {
  for (const char* d : {"--u 1.0 --v 2.0 --severity 4", "--u 6.0 --v 3.0 --severity 2",
                        "--u 9.0 --v 1.0 --severity 5"})
    ASSERT_EQ(Flue("defects add " + db_ + " " + d, temp_).exit_code, 0);
  if (!io::testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  io::testing::FakeVehicle vehicle({}, temp_ / "stored.json");
  ASSERT_TRUE(vehicle.ready());
  const Result r = Review(db_,
                          "octagonal on\nplan\nexport-plan " + (temp_ / "m") + "\nupload " +
                              vehicle.address() + "\nquit\n",
                          temp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("reinspection order:"), std::string::npos) << r.out;
  const auto summary = nlohmann::json::parse(io::testing::ReadFile(temp_ / "m/reinspection.json"));
  ASSERT_EQ(summary["poses"].size(), 3u);
  const io::Mission plan = io::ReadQgcPlan(temp_ / "m/reinspect.plan");
  const auto stored = nlohmann::json::parse(io::testing::ReadFile(temp_ / "stored.json"));
  ASSERT_EQ(stored.size(), plan.items.size());
  for (std::size_t i = 0; i < plan.items.size(); ++i)
    EXPECT_EQ(stored[i]["command"], plan.items[i].command) << i;
  EXPECT_NE(r.err.find("uploaded " + std::to_string(plan.items.size()) + " items"),
            std::string::npos)
      << r.err;

  const Result nobody = Review(db_, "plan\nupload udp:127.0.0.1:9\nquit\n", temp_);
  EXPECT_EQ(nobody.exit_code, 2);
  EXPECT_NE(nobody.err.find("no answer from system 1"), std::string::npos) << nobody.err;
}

// The 3D view: the project's mesh drawn, each defect's marker where the
// orbit camera projects its wall point.
TEST_F(ReviewGui, The3dViewDrawsTheMeshAndTheMarkers) {
  ASSERT_EQ(
      Flue("project " + db_ + " --mesh " + (temp_ / "f/ground_truth/mesh.ply"), temp_).exit_code,
      0);
  ASSERT_EQ(Flue("defects add " + db_ + " --u 2.0 --v 2.5 --severity 5", temp_).exit_code, 0);
  const Result r = Review(
      db_, "view3d on\norbit -70 15 12\nframes 2\nscreenshot " + (temp_ / "3d.png") + "\nquit\n",
      temp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("3D view: "), std::string::npos) << r.err;
  const cv::Mat shot = cv::imread(temp_ / "3d.png");
  ASSERT_EQ(shot.cols, 1280);
  OrbitCamera orbit;
  orbit.Frame(io::ReadWallFile(temp_ / "w"));
  orbit.yaw_deg = -70;
  orbit.pitch_deg = 15;
  orbit.distance_m = 12;
  const io::WallImageGrid wall = io::ReadWallFile(temp_ / "w");
  const auto marker = orbit.ScreenAt(wall.WorldPoint({2.0, 2.5}), {1280, 800});
  ASSERT_TRUE(marker);
  const int x = static_cast<int>(std::lround(marker->x())),
            y = static_cast<int>(std::lround(marker->y()));
  ASSERT_TRUE(x >= 0 && x < 1280 && y >= 0 && y < 800) << marker->transpose();
  EXPECT_TRUE(Near(At(shot, x, y), 255, 30, 30)) << At(shot, x, y);
  // The chimney fills the middle of the view (the target, the axis's
  // middle, projects there): not the background.
  EXPECT_FALSE(Near(At(shot, 640, 400), 31, 31, 33)) << At(shot, 640, 400);
  // A column far left of the chimney is background.
  EXPECT_TRUE(Near(At(shot, 60, 400), 31, 31, 33)) << At(shot, 60, 400);
}

// Batch mode: the same session headless on OSMesa (no display) draws the
// same picture as the window under Xvfb.
TEST_F(ReviewGui, OffscreenBatchDrawsWhatTheWindowDraws) {
  ASSERT_EQ(Flue("defects add " + db_ + " --u 3.2 --v 1.9 --severity 5", temp_).exit_code, 0);
  const std::string script = "view 3.0 2.0 2\nlayer deviation 0.3\nframes 2\nscreenshot ";
  const Result window = Review(db_, script + (temp_ / "window.png") + "\nquit\n", temp_);
  ASSERT_EQ(window.exit_code, 0) << window.err;
  const Result batch = Review(db_, script + (temp_ / "batch.png") + "\nquit\n", temp_, true);
  ASSERT_EQ(batch.exit_code, 0) << batch.err;
  const cv::Mat a = cv::imread(temp_ / "window.png"), b = cv::imread(temp_ / "batch.png");
  ASSERT_EQ(a.size(), b.size());
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  cv::Mat grey;
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  // The status line shows the pointer, which only the window has.
  const cv::Mat below_status = grey.rowRange(30, grey.rows);
  EXPECT_LT(cv::countNonZero(below_status > 2), below_status.total() / 1000);
  EXPECT_TRUE(Near(At(b, 740, 450), 255, 30, 30)) << At(b, 740, 450);  // the marker
  // Without --script there is nobody to click: refused.
  EXPECT_EQ(
      RunShell("env -u DISPLAY " + std::string(FLUE_REVIEW_BINARY) + " " + db_ + " --offscreen",
               temp_)
          .exit_code,
      2);
}

TEST_F(ReviewGui, AMissingProjectOrABadScriptIsNamed) {
  const Result missing =
      Review(temp_ / "nothing.db", "frames 1\nscreenshot " + (temp_ / "m.png") + "\nquit\n", temp_);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nothing.db: no such project"), std::string::npos) << missing.err;
  EXPECT_TRUE(fs::exists(temp_ / "m.png"));  // the window showed the message and kept running
  io::testing::WriteFile(temp_ / "corrupt.db", "not a database at all, just text\n");
  const Result corrupt = Review(temp_ / "corrupt.db", "quit\n", temp_);
  EXPECT_EQ(corrupt.exit_code, 2);
  EXPECT_NE(corrupt.err.find("not a flue project database"), std::string::npos) << corrupt.err;
  const Result bad = Review(db_, "fit\nwiggle 3\nquit\n", temp_);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("session.txt:2: unknown command 'wiggle'"), std::string::npos) << bad.err;
  EXPECT_TRUE(io::ProjectDatabase(db_).Defects().empty());
  // The 3D view of a project that did not open is a script error, not a crash.
  const Result view3d = Review(temp_ / "nothing.db", "view3d on\nquit\n", temp_, true);
  EXPECT_EQ(view3d.exit_code, 2);
  EXPECT_NE(view3d.err.find("session.txt:1: no project is open"), std::string::npos) << view3d.err;
}

}  // namespace
}  // namespace flue::review
