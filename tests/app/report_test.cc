// flue report as its readers meet it: the report of a small project opened in
// headless Chromium (Debian's chromium), whose page checks itself (selftest.js:
// tiles loaded, a mark and a row per defect, a row click moves the viewer, no
// errors) and writes its verdict into the DOM; the PDF counted by pdfinfo and
// rendered by pdftoppm; and the projects that lack something.

#include <filesystem>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/dataset.h"
#include "io/wall_file.h"
#include "tests/support/flight_fixture.h"

namespace flue::app {
namespace {

namespace fs = std::filesystem;
using io::testing::TempDir;
using Result = io::testing::CommandResult;

Result Shell(const std::string& command_line, const TempDir& temp) {
  return io::testing::RunShell(command_line, temp);
}
Result Flue(const std::string& args, const TempDir& temp) {
  return Shell(std::string(FLUE_BINARY) + " " + args, temp);
}

// Headless Chromium on a page of the report; its own profile under `temp`.
Result Chromium(const std::string& args, const std::string& url, const TempDir& temp) {
  return Shell("chromium --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir=" +
                   (temp / "chromium-profile") + " --window-size=1280,1000 " + args + " '" + url +
                   "'",
               temp);
}

// The verdict selftest.js writes into the page, read from the DOM Chromium dumps.
// The budget (virtual milliseconds) outlasts the self-test's own waits (30 s
// for the tiles, 10 s for the view to settle), so a page that fails says how.
nlohmann::json SelfTest(const std::string& report_dir, const TempDir& temp) {
  const Result dom =
      Chromium("--virtual-time-budget=60000 --dump-dom",
               "file://" + fs::absolute(report_dir).string() + "/index.html?selftest", temp);
  EXPECT_EQ(dom.exit_code, 0) << dom.err;
  std::smatch m;
  if (!std::regex_search(dom.out, m, std::regex("FLUE-SELFTEST (\\{.*\\})"))) {
    ADD_FAILURE() << "no self-test verdict in the page:\n" << dom.out.substr(0, 4000);
    return nlohmann::json::object();
  }
  // The DOM escapes what HTML would read as markup.
  std::string text = std::regex_replace(m[1].str(), std::regex("&quot;"), "\"");
  text = std::regex_replace(text, std::regex("&lt;"), "<");
  text = std::regex_replace(text, std::regex("&gt;"), ">");
  text = std::regex_replace(text, std::regex("&amp;"), "&");
  return nlohmann::json::parse(text);
}

// window.FLUE_REPORT from data.js.
nlohmann::json ReportData(const std::string& report_dir) {
  std::string text = io::testing::ReadFile(report_dir + "/data.js");
  const std::string head = "window.FLUE_REPORT = ";
  EXPECT_EQ(text.rfind(head, 0), 0u);
  text = text.substr(head.size());
  return nlohmann::json::parse(text.substr(0, text.rfind(';')));
}

// A simulated mock-up flight, its wall unwrapped with Deep Zoom layers, and a
// project on both (as tests/app/review_gui_test.cc makes it).
class Report : public ::testing::Test {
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

  // The wall point at the centre of cam0's view in frame 3: seen by the flight.
  Eigen::Vector2d SeenPoint() const {
    io::DatasetOptions o;
    o.root = temp_ / "f";
    o.poses_path = temp_ / "f/ground_truth/trajectory.csv";
    const io::Dataset flight = io::LoadDataset(o);
    const io::WallImageGrid wall = io::ReadWallFile(temp_ / "w");
    const Eigen::Isometry3d world_from_cam = flight.BodyPoseAtFrame(0, 3).world_from_body *
                                             flight.cameras[0].calibration.cam_from_body.inverse();
    const Eigen::Isometry3d chimney_from_world = wall.axis.ChimneyFromWorld();
    Eigen::Vector3d p = chimney_from_world * world_from_cam.translation();
    const Eigen::Vector3d ray = chimney_from_world.linear() * world_from_cam.linear().col(2);
    while (p.head<2>().norm() < wall.axis.RadiusAt(p.z())) p += 0.001 * ray;
    double theta = std::atan2(p.y(), p.x());
    if (theta < 0) theta += 2 * M_PI;
    return {theta * wall.axis.RadiusAt(p.z()), p.z()};
  }

  // A point the flight saw, a box beside it, one defect far off the wall.
  void AddDefects() {
    const Eigen::Vector2d seen = SeenPoint();
    const auto add = [&](const std::string& args) {
      const Result r = Flue("defects add " + db_ + " " + args, temp_);
      ASSERT_EQ(r.exit_code, 0) << r.err;
    };
    add("--u " + std::to_string(seen.x()) + " --v " + std::to_string(seen.y()) +
        " --category crack --severity 4 --note 'hairline crack'");
    add("--u " + std::to_string(seen.x() + 2.5) +
        " --v 3.4 --box 0.4x0.2 --category "
        "missing_brick --severity 5");
    add("--u 1.0 --v 40 --category spalling --severity 2 --note 'above the top'");
  }

  TempDir temp_;
  std::string db_;
};

TEST_F(Report, OpensInChromiumWithEveryDefectAndTheViewerFollowsTheTable) {
  AddDefects();
  const std::string out = temp_ / "report";
  const Result r = Flue("-q report " + db_ + " --out " + out, temp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 defect(s) (1 off the wall)"), std::string::npos) << r.out;
  for (const char* file :
       {"index.html", "print.html", "report.js", "openseadragon.min.js", "wall/colour.dzi",
        "wall/deviation.dzi", "img/defect_1.jpg", "img/defect_2.jpg", "img/defect_1_view1.jpg",
        "img/overview.jpg", "img/coverage.png", "mission/reinspect.plan"})
    EXPECT_TRUE(fs::exists(out + "/" + file)) << file;
  EXPECT_FALSE(fs::exists(out + "/img/defect_3.jpg"));  // off the wall: said, not cropped

  const nlohmann::json data = ReportData(out);
  ASSERT_EQ(data["defects"].size(), 3u);
  EXPECT_EQ(data["defects"][0]["on_wall"], true);
  EXPECT_TRUE(data["defects"][0].contains("depth_mm"));
  EXPECT_GE(data["defects"][0]["views"].size(), 1u);
  EXPECT_EQ(data["defects"][2]["on_wall"], false);
  EXPECT_NE(data["defects"][2]["problems"][0].get<std::string>().find("outside the wall"),
            std::string::npos);
  EXPECT_EQ(data["mission"]["poses"].size(), 2u);  // the two on the wall
  EXPECT_GT(data["coverage"]["seen_fraction"].get<double>(), 0.5);

  nlohmann::json verdict = SelfTest(out, temp_);
  EXPECT_EQ(verdict["ok"], true) << verdict.dump(2);
  EXPECT_EQ(verdict["marks"], 2) << verdict.dump(2);
  EXPECT_EQ(verdict["rows"], 3) << verdict.dump(2);
  EXPECT_GT(verdict["tiles"].get<int>(), 0);
  EXPECT_TRUE(verdict["errors"].empty()) << verdict.dump(2);

  // The screenshot, kept as the test's artefact: the view the self-test ends in
  // (the row's defect chosen, the viewer on it).
  fs::create_directories(FLUE_TEST_ARTEFACTS);
  const std::string png = std::string(FLUE_TEST_ARTEFACTS) + "/report_screenshot.png";
  fs::remove(png);
  const Result shot =
      Chromium("--virtual-time-budget=60000 --screenshot=" + png,
               "file://" + fs::absolute(out).string() + "/index.html?selftest", temp_);
  ASSERT_EQ(shot.exit_code, 0) << shot.err;
  const cv::Mat image = cv::imread(png);
  ASSERT_FALSE(image.empty()) << png;
  EXPECT_EQ(image.cols, 1280);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  EXPECT_GT(stddev[0], 10) << "a blank screenshot";
}

TEST_F(Report, PdfHasOnePagePerDefectAndRendersWithPoppler) {
  AddDefects();
  const std::string out = temp_ / "report";
  const Result r = Flue("-q report " + db_ + " --out " + out + " --pdf", temp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out + "/report.pdf")) << r.out;
  const Result info = Shell("pdfinfo " + out + "/report.pdf", temp_);
  ASSERT_EQ(info.exit_code, 0) << info.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(info.out, m, std::regex("Pages:\\s+(\\d+)"))) << info.out;
  EXPECT_EQ(std::stoi(m[1]), 1 + 3) << "the overview and one page a defect";
  const Result render =
      Shell("pdftoppm -r 40 -png " + out + "/report.pdf " + (temp_ / "page"), temp_);
  ASSERT_EQ(render.exit_code, 0) << render.err;
  // Page 2 is defect 1's: its crops make it far from a blank page.
  std::string page2;
  for (const auto& e : fs::directory_iterator(temp_.path()))
    if (std::regex_match(e.path().filename().string(), std::regex("page-0*2\\.png")))
      page2 = e.path().string();
  ASSERT_FALSE(page2.empty());
  const cv::Mat page = cv::imread(page2);
  ASSERT_FALSE(page.empty());
  cv::Scalar mean, stddev;
  cv::meanStdDev(page, mean, stddev);
  EXPECT_GT(stddev[0], 20) << "defect 1's page has no picture";
  const Result text = Shell("pdftotext " + out + "/report.pdf -", temp_);
  EXPECT_NE(text.out.find("Defect 3"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("outside the wall"), std::string::npos) << text.out;
}

TEST_F(Report, MaxZoomCarriesOnlyTheCoarserLevels) {
  const std::string out = temp_ / "report";
  const Result r = Flue("-q report " + db_ + " --out " + out + " --max-zoom 40 --json", temp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(s["carried_mm_per_px"].get<double>(), 40);  // 10 mm/px, two levels up
  const io::WallImageGrid wall = io::ReadWallFile(temp_ / "w");
  const std::string dzi = io::testing::ReadFile(out + "/wall/colour.dzi");
  EXPECT_NE(dzi.find("Width=\"" + std::to_string((wall.width_px + 3) / 4) + "\""),
            std::string::npos)
      << dzi;
  const int levels = s["levels"];
  EXPECT_TRUE(fs::exists(out + "/wall/colour_files/" + std::to_string(levels - 1)));
  EXPECT_FALSE(fs::exists(out + "/wall/colour_files/" + std::to_string(levels)));
  const Result full = Flue("-q report " + db_ + " --out " + (temp_ / "full") + " --json", temp_);
  ASSERT_EQ(full.exit_code, 0) << full.err;
  EXPECT_EQ(nlohmann::json::parse(full.out)["levels"].get<int>(), levels + 2);
  EXPECT_LT(s["bytes"].get<double>(), nlohmann::json::parse(full.out)["bytes"].get<double>());
}

TEST_F(Report, ProjectWithoutAWallSaysSoWhereTheWallWouldBe) {
  const std::string db = temp_ / "nowall.db";
  ASSERT_EQ(Flue("project " + db + " --flight " + (temp_ / "f"), temp_).exit_code, 0);
  ASSERT_EQ(Flue("defects add " + db + " --u 1 --v 1 --note 'marked on site'", temp_).exit_code, 0);
  const std::string out = temp_ / "report";
  const Result r = Flue("-q report " + db + " --out " + out, temp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("no wall"), std::string::npos) << r.out;
  const nlohmann::json data = ReportData(out);
  EXPECT_TRUE(data["wall"].is_null());
  EXPECT_NE(data["mission"]["problem"].get<std::string>().find("no wall"), std::string::npos);
  nlohmann::json verdict = SelfTest(out, temp_);
  EXPECT_EQ(verdict["ok"], true) << verdict.dump(2);
  EXPECT_EQ(verdict["checks"]["no_wall_is_said"], true) << verdict.dump(2);
  EXPECT_EQ(verdict["rows"], 1) << verdict.dump(2);

  // Written again into the same folder: replaced. Into a folder with other
  // files (the wall's): refused, nothing removed.
  EXPECT_EQ(Flue("-q report " + db + " --out " + out, temp_).exit_code, 0);
  const Result other = Flue("report " + db + " --out " + (temp_ / "w"), temp_);
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("not a flue report"), std::string::npos) << other.err;
  EXPECT_TRUE(fs::exists(temp_ / "w/wall.json"));
  EXPECT_FALSE(fs::exists(temp_ / "w/index.html"));

  // No project at all is bad input, nothing written.
  const Result none = Flue("report " + (temp_ / "none.db") + " --out " + (temp_ / "r2"), temp_);
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("no such project"), std::string::npos) << none.err;
}

TEST_F(Report, MissingSourceImageIsSaidInItsPlace) {
  AddDefects();
  // The best view of defect 1, as a first report finds it, then removed.
  const Result first = Flue("-q report " + db_ + " --out " + (temp_ / "r1") + " --views 1", temp_);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const nlohmann::json before = ReportData(temp_ / "r1");
  ASSERT_EQ(before["defects"][0]["views"].size(), 1u);
  const std::string image = before["defects"][0]["views"][0]["image"];
  std::string removed;
  for (const auto& e : fs::recursive_directory_iterator(temp_ / "f/mav0"))
    if (e.path().filename() == image && removed.empty()) removed = e.path().string();
  ASSERT_FALSE(removed.empty()) << image;
  fs::remove(removed);
  const std::string out = temp_ / "report";
  const Result r = Flue("-q report " + db_ + " --out " + out + " --views 1", temp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("is missing"), std::string::npos) << r.out;
  const nlohmann::json data = ReportData(out);
  EXPECT_TRUE(data["defects"][0]["views"].empty());
  bool said = false;
  for (const auto& p : data["defects"][0]["problems"])
    said = said || p.get<std::string>().find(image + " is missing") != std::string::npos;
  EXPECT_TRUE(said) << data["defects"][0].dump(2);
  nlohmann::json verdict = SelfTest(out, temp_);
  EXPECT_EQ(verdict["ok"], true) << verdict.dump(2);  // no broken image in the page
}

}  // namespace
}  // namespace flue::app
