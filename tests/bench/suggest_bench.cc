// Defect suggestions at the paper's scale: a 228 Mpx deviation layer (8,640 x
// 26,400 px at 2 mm/px: a 2.75 m chimney's circumference, 52.8 m of it) of
// running-bond brick with joints, noise, a ramp round the wall and 200 drawn
// defects, scanned by `flue defects suggest`'s job in a process of its own (its
// peak RSS from wait4), against the peer: reading every tile of the same layer
// (decode alone), in the same run. The layer is written once and kept.
//
//   build/tests/bench/flue_bench_suggest [--dir DIR]   (default /tmp/flue_bench_suggest; ~1 GB)

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "io/allocator.h"
#include "io/stopwatch.h"
#include "io/tiled_tiff.h"
#include "io/tiled_tiff_reader.h"
#include "io/wall_file.h"
#include "pipeline/suggest_job.h"

namespace {

namespace fs = std::filesystem;
constexpr int kWidth = 8640, kHeight = 26400, kTile = 256, kDefects = 200;
constexpr double kPx = 0.002;

std::uint64_t Hash(std::uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  return x ^ (x >> 33);
}
double Unit(std::uint64_t x) { return static_cast<double>(Hash(x) >> 11) / 9007199254740992.0; }

// Defect k: a box (missing brick or spall) at a random place.
cv::Rect DefectBox(int k) {
  const int w = 60 + static_cast<int>(80 * Unit(3 * k)),
            h = 30 + static_cast<int>(60 * Unit(3 * k + 1));
  const int x = static_cast<int>((kWidth - w) * Unit(3 * k + 2));
  const int y = static_cast<int>((kHeight - h) * Unit(7 * k + 5));
  return {x, y, w, h};
}

cv::Mat Tile(int tx, int ty) {
  cv::Mat t(kTile, kTile, CV_32FC1);
  cv::randn(t, 0, 0.3);
  const double course = 0.075, pitch = 0.26;
  for (int r = 0; r < kTile; ++r)
    for (int c = 0; c < kTile; ++c) {
      const double u = (tx * kTile + c) * kPx, v = (ty * kTile + r) * kPx;
      const int row = static_cast<int>(v / course);
      const bool joint =
          std::fmod(v, course) < 0.01 || std::fmod(u + (row % 2 ? pitch / 2 : 0), pitch) < 0.01;
      t.at<float>(r, c) += static_cast<float>((joint ? 8 : 0) + 4 * std::sin(2 * M_PI * u / 2.1));
    }
  const cv::Rect tile(tx * kTile, ty * kTile, kTile, kTile);
  for (int k = 0; k < kDefects; ++k) {
    const cv::Rect d = DefectBox(k) & tile;
    if (d.area() > 0) t(d - tile.tl()) += k % 2 ? 25 : 10;
  }
  return t;
}

void WriteLayer(const std::string& dir) {
  if (fs::exists(dir + "/wall.json") && fs::exists(dir + "/deviation_mm.tif")) return;
  fs::create_directories(dir);
  const auto start = flue::SteadyClock::now();
  flue::io::TiledTiffOptions o;
  o.tile_px = kTile;
  o.overviews = false;
  flue::io::WriteTiledTiff(dir + "/deviation_mm.tif", kWidth, kHeight, CV_32FC1, Tile, o);
  flue::io::WallImageGrid grid;
  grid.axis.radius_m = kWidth * kPx / (2 * M_PI);
  grid.mm_per_px = kPx * 1000;
  grid.width_px = kWidth;
  grid.height_px = kHeight;
  grid.v_max_m = kHeight * kPx;
  flue::io::WriteWallFile(dir + "/wall.json", grid, {{"deviation_mm", "deviation_mm.tif"}}, {});
  std::printf("wrote the 228 Mpx layer in %.0f s\n", flue::SecondsSince(start));
}

// Runs `work` in a child; its wall time and peak RSS (MB).
template <typename Work>
std::pair<double, double> InChild(Work work) {
  const auto start = flue::SteadyClock::now();
  const pid_t pid = fork();
  if (pid == 0) _exit(work());
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) std::printf("child failed (%d)\n", status);
  return {flue::SecondsSince(start), usage.ru_maxrss / 1024.0};
}

}  // namespace

int main(int argc, char** argv) {
  flue::KeepFreedMemoryForReuse();  // as the flue binary does
  std::string dir = "/tmp/flue_bench_suggest";
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--dir") == 0) dir = argv[i + 1];
  WriteLayer(dir);
  const auto [read_s, read_mb] = InChild([&] {
    flue::io::TiledTiffReader reader(dir + "/deviation_mm.tif");
    double sum = 0;
    for (int ty = 0; ty * kTile < kHeight; ++ty)
      for (int tx = 0; tx * kTile < kWidth; ++tx) sum += reader.ReadTile(0, tx, ty).at<float>(0, 0);
    return sum > 1e30 ? 1 : 0;
  });
  const auto [suggest_s, suggest_mb] = InChild([&] {
    flue::pipeline::SuggestSummary s;
    const auto found = flue::pipeline::SuggestDefects(dir, {}, &s);
    int hit = 0;
    for (int k = 0; k < kDefects; ++k) {
      const cv::Rect d = DefectBox(k);
      for (const auto& c : found)
        if ((c.found.box & d).area() > 0) {
          ++hit;
          break;
        }
    }
    std::printf("suggest: %zu blocks, %zu candidates, %d of %d drawn defects found, %.1f s\n",
                s.blocks, found.size(), hit, kDefects, s.seconds);
    std::fflush(stdout);
    return 0;
  });
  std::printf(
      "228 Mpx wall (%d x %d px): suggestions %.1f s, peak RSS %.0f MB (goal <= 60 s, <= 1024 "
      "MB); peer, reading every tile: %.1f s, %.0f MB; ratio %.1f\n",
      kWidth, kHeight, suggest_s, suggest_mb, read_s, read_mb, suggest_s / read_s);
  return 0;
}
