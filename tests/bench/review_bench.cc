// flue-review on a paper-sized wall: a 19,000 x 12,000 px (228 Mpx) colour and
// deviation pyramid, panned by script under Xvfb. Prints frames per second
// and flue-review's peak RSS (goal: >= 30 frames/s, < 500 MB), and as the peer
// measured in the same run the naive viewer's way: the full-resolution level
// decoded into memory whole (its time and RSS).
//
//   build/tests/bench/flue_bench_review [WORK_DIR]   (default /tmp/flue_review_bench;
//   the pyramids are written once and reused)

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "io/deep_zoom.h"
#include "tests/bench/bench_bricks.h"
#include "io/json_file.h"
#include "io/project_db.h"
#include "io/stopwatch.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr int kWidth = 19000, kHeight = 12000;
constexpr double kMmPerPx = 0.9;

cv::Mat Bricks(const cv::Rect& r, bool deviation) {
  return flue::bench::Bricks(r, deviation, 75, 250, 8);
}

int Run(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace flue;
  const fs::path dir = argc > 1 ? argv[1] : "/tmp/flue_review_bench";
  const fs::path wall = dir / "wall";
  fs::create_directories(wall);
  if (!fs::exists(wall / "deviation.dzi")) {
    const auto start = Clock::now();
    io::DeepZoomOptions o;
    io::WriteDeepZoom((wall / "colour").string(), {kWidth, kHeight}, CV_8UC3,
                      [](const cv::Rect& r) { return Bricks(r, false); }, o);
    io::WriteDeepZoom((wall / "deviation").string(), {kWidth, kHeight}, CV_8UC3,
                      [](const cv::Rect& r) { return Bricks(r, true); }, o);
    std::printf("wrote the 2 x %.0f Mpx pyramids in %.0f s\n", kWidth * 1e-6 * kHeight,
                std::chrono::duration<double>(Clock::now() - start).count());
  }
  const double radius = kWidth * kMmPerPx / 1000 / (2 * M_PI);
  const nlohmann::json j = {
      {"format", "flue unwrapped wall 1"},
      {"axis",
       {{"base_m", {0, 0, 0}},
        {"direction", {0, 0, 1}},
        {"radius_m", radius},
        {"taper", 0},
        {"height_m", kHeight * kMmPerPx / 1000}}},
      {"mm_per_px", kMmPerPx},
      {"width_px", kWidth},
      {"height_px", kHeight},
      {"u_min_m", 0.0},
      {"v_min_m", 0.0},
      {"v_max_m", kHeight * kMmPerPx / 1000},
      {"deviation", {{"false_colour_range_mm", 10.0}}},
      {"layers", {{"colour_dzi", "colour.dzi"}, {"deviation_dzi", "deviation.dzi"}}}};
  io::WriteJsonFile((wall / "wall.json").string(), j);
  const std::string project = (dir / "project.db").string();
  io::ProjectDatabase(project).SetInput("wall", wall.string());

  // flue-review panning at full resolution (both layers), then zoomed out.
  const fs::path script = dir / "pan.txt";
  std::ofstream(script) << "view 2.0 5.0 0.9\nlayer deviation 0.4\nframes 5\n"
                           "bench-pan 400 -12 0\n"
                           "view 8.0 5.0 0.9\nbench-pan 200 0 -9\n"
                           "view 8.0 5.0 8\nbench-pan 200 -10 0\nquit\n";
  const std::string review = std::string(FLUE_REVIEW_BINARY);
  std::printf("flue-review %s, 1280x800 window under Xvfb (Mesa llvmpipe):\n", project.c_str());
  std::fflush(stdout);
  const int rc = Run("xvfb-run -a -s '-screen 0 1600x1000x24' " + review + " " + project +
                     " --size 1280x800 --script " + script.string());
  if (rc != 0) {
    std::fprintf(stderr, "flue-review exited with %d\n", rc);
    return 1;
  }

  // The peer, in a fresh process: the full-resolution colour level in memory
  // whole, as a viewer without a pyramid holds it (decoded from the same tiles).
  std::fflush(stdout);
  const pid_t child = fork();
  if (child == 0) {
    const auto start = Clock::now();
    cv::Mat whole(kHeight, kWidth, CV_8UC3);
    const int level = static_cast<int>(std::ceil(std::log2(kWidth)));
    for (int row = 0; row * 254 < kHeight; ++row)
      for (int col = 0; col * 254 < kWidth; ++col) {
        const cv::Mat tile = cv::imread((wall / "colour_files" / std::to_string(level) /
                                         (std::to_string(col) + "_" + std::to_string(row) + ".jpg"))
                                            .string());
        const int x0 = col * 254, y0 = row * 254;
        const cv::Rect inner(col > 0 ? 1 : 0, row > 0 ? 1 : 0, std::min(254, kWidth - x0),
                             std::min(254, kHeight - y0));
        tile(inner).copyTo(whole(cv::Rect(x0, y0, inner.width, inner.height)));
      }
    std::printf(
        "peer, the colour level decoded whole: %.1f s before a first frame, peak RSS %.0f MB\n",
        std::chrono::duration<double>(Clock::now() - start).count(), PeakRssMb());
    std::fflush(stdout);
    std::_Exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  return 0;
}
