// flue report on a paper-sized wall: a synthetic 30,000 x 7,600 px (228 Mpx)
// colour and deviation pyramid at 2 mm/px with 40 defects, reported at
// --max-zoom 2 (every level carried). Prints the report's time, peak RSS and
// size (goal: <= 60 s, <= 300 MB), and as the peer measured in the same run a
// plain copy of the same pyramids (cp -r): the least any report carrying them costs.
//
//   build/tests/bench/flue_bench_report [WORK_DIR]   (default /tmp/flue_report_bench;
//   the pyramids are written once and reused)

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "io/deep_zoom.h"
#include "tests/bench/bench_bricks.h"
#include "io/json_file.h"
#include "io/project_db.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr int kWidth = 30000, kHeight = 7600;
constexpr double kMmPerPx = 2;

cv::Mat Bricks(const cv::Rect& r, bool deviation) {
  return flue::bench::Bricks(r, deviation, 38, 125, 4);
}

struct Timed {
  int exit_code = -1;
  double seconds = 0;
  double peak_rss_mb = 0;
};

// Runs argv, its wall time and peak RSS (wait4).
Timed RunTimed(const std::vector<std::string>& args) {
  const auto start = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  Timed t;
  t.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  t.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  t.peak_rss_mb = usage.ru_maxrss / 1024.0;
  return t;
}

double FolderMb(const fs::path& dir) {
  std::uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) bytes += e.file_size();
  return bytes / 1e6;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace flue;
  const fs::path dir = argc > 1 ? argv[1] : "/tmp/flue_report_bench";
  const fs::path wall = dir / "wall";
  fs::create_directories(wall);
  if (!fs::exists(wall / "deviation.dzi")) {
    const auto start = Clock::now();
    io::WriteDeepZoom((wall / "colour").string(), {kWidth, kHeight}, CV_8UC3,
                      [](const cv::Rect& r) { return Bricks(r, false); });
    io::WriteDeepZoom((wall / "deviation").string(), {kWidth, kHeight}, CV_8UC3,
                      [](const cv::Rect& r) { return Bricks(r, true); });
    std::printf("wrote the 2 x %.0f Mpx pyramids in %.0f s\n", kWidth * 1e-6 * kHeight,
                std::chrono::duration<double>(Clock::now() - start).count());
  }
  const double radius = kWidth * kMmPerPx / 1000 / (2 * M_PI);
  const double height = kHeight * kMmPerPx / 1000;
  io::WriteJsonFile(
      (wall / "wall.json").string(),
      {{"format", "flue unwrapped wall 1"},
       {"axis",
        {{"base_m", {0, 0, 0}},
         {"direction", {0, 0, 1}},
         {"radius_m", radius},
         {"taper", 0},
         {"height_m", height}}},
       {"mm_per_px", kMmPerPx},
       {"width_px", kWidth},
       {"height_px", kHeight},
       {"u_min_m", 0.0},
       {"v_min_m", 0.0},
       {"v_max_m", height},
       {"deviation", {{"false_colour_range_mm", 10.0}}},
       {"layers", {{"colour_dzi", "colour.dzi"}, {"deviation_dzi", "deviation.dzi"}}}});
  const std::string project = (dir / "project.db").string();
  fs::remove(project);
  {
    io::ProjectDatabase db(project);
    db.SetInput("wall", wall.string());
    for (int i = 0; i < 40; ++i) {  // spread over the wall, every 5th a box
      io::DefectRecord d;
      d.u_m = (i * 7.3 + 1) - std::floor((i * 7.3 + 1) / (2 * M_PI * radius)) * 2 * M_PI * radius;
      d.v_m = 0.5 + std::fmod(i * 1.7, height - 1);
      if (i % 5 == 0) d.width_m = 0.3, d.height_m = 0.15;
      d.severity = 1 + i % 5;
      d.note = "bench defect " + std::to_string(i);
      db.AddDefect(d);
    }
  }

  const fs::path out = dir / "report";
  fs::remove_all(out);
  std::printf("flue report of %s: 2 x %.0f Mpx at %.0f mm/px, 40 defects, --max-zoom 2\n",
              project.c_str(), kWidth * 1e-6 * kHeight, kMmPerPx);
  std::fflush(stdout);
  const Timed report =
      RunTimed({FLUE_BINARY, "-q", "report", project, "--out", out.string(), "--max-zoom", "2"});
  if (report.exit_code != 0) {
    std::fprintf(stderr, "flue report exited with %d\n", report.exit_code);
    return 1;
  }
  const double report_mb = FolderMb(out);

  const fs::path copy = dir / "copy";
  fs::remove_all(copy);
  fs::create_directories(copy);
  const Timed cp = RunTimed({"cp", "-r", (wall / "colour_files").string(),
                             (wall / "deviation_files").string(), copy.string()});
  const double copy_mb = FolderMb(copy);
  fs::remove_all(copy);

  std::printf("flue report: %.1f s, peak RSS %.0f MB, %.0f MB written (goal <= 60 s, <= 300 MB)\n",
              report.seconds, report.peak_rss_mb, report_mb);
  std::printf("cp -r of the two pyramids (peer): %.1f s, %.0f MB\n", cp.seconds, copy_mb);
  std::printf("ratio report / cp: %.2f x the time, %.3f x the size\n", report.seconds / cp.seconds,
              report_mb / copy_mb);
  return report.seconds <= 60 && report_mb <= 300 ? 0 : 1;
}
