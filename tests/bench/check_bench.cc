// flue check on a 10,000-stereo-pair flight index (1920x1200 PNGs, 200 Hz poses
// for the whole flight). Goal (issue "Foundation"): under 5 s on the 2-core
// machine, reading image headers only. Peers measured in the same run:
//   - header floor: open + read 29 bytes of every image and nothing else;
//   - naive decode: cv::imread of every image, timed on the first 100 and scaled.
//
//   build/tests/bench/flue_bench_check [--pairs N]

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include "io/flight_check.h"
#include "io/frame_index.h"
#include "io/pose_file.h"
#include "io/stopwatch.h"
#include "simulation/simulator.h"

namespace {

namespace fs = std::filesystem;

int pairs = 10000;
fs::path flight;

// A full-size sample, then data.csv rows for `pairs` frames per camera, each
// image a hard link to one of the two rendered frames (a real file to open).
void MakeFlight() {
  flight = fs::temp_directory_path() / ("flue-bench-check-" + std::to_string(pairs));
  fs::remove_all(flight);
  flue::sim::SimulateOptions options;
  options.out_dir = flight.string();
  options.frames = 2;
  options.width = 1920;
  options.height = 1200;
  options.mesh_spacing_m = 0;
  flue::sim::Simulate(options);
  const std::int64_t start_ns = 1'700'000'000'000'000'000LL;
  for (const char* cam : {"cam0", "cam1"}) {
    const fs::path data = flight / "mav0" / cam / "data";
    const fs::path source = data / "1700000000000000000.png";
    const fs::path kept = flight / (std::string(cam) + "-frame.png");
    fs::rename(source, kept);
    fs::remove(data / "1700000000100000000.png");
    std::vector<flue::io::FrameRecord> frames;
    for (int i = 0; i < pairs; ++i) {
      const std::int64_t t = start_ns + i * 100'000'000LL;
      frames.push_back({t, std::to_string(t) + ".png", 0});
      fs::create_hard_link(kept, data / frames.back().file);
    }
    flue::io::WriteFrameCsv((flight / "mav0" / cam / "data.csv").string(),
                            flue::io::FrameIndex(data.string(), frames));
  }
  std::vector<flue::io::StampedPose> poses;
  for (std::int64_t t = start_ns - 500'000'000LL;
       t < start_ns + pairs * 100'000'000LL + 500'000'000LL; t += 5'000'000LL) {
    poses.push_back({t, Eigen::Isometry3d::Identity()});
  }
  flue::io::WriteEurocPoses((flight / "poses.csv").string(), flue::io::Trajectory(poses));
}

flue::io::FlightReport RunCheck() {
  flue::io::FlightCheckOptions options;
  options.dataset.root = flight.string();
  return flue::io::CheckFlight(options);
}

void BM_FlueCheck(benchmark::State& state) {
  for (auto _ : state) {
    const flue::io::FlightReport report = RunCheck();
    if (!report.problems.items().empty()) state.SkipWithError("the benchmark flight is not clean");
    benchmark::DoNotOptimize(report.stereo_pairs);
  }
  state.counters["pairs"] = pairs;
}
BENCHMARK(BM_FlueCheck)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_HeaderFloor(benchmark::State& state) {
  for (auto _ : state) {
    char head[29];
    std::size_t read = 0;
    for (const char* cam : {"cam0", "cam1"}) {
      for (const auto& entry : fs::directory_iterator(flight / "mav0" / cam / "data")) {
        std::ifstream in(entry.path(), std::ios::binary);
        in.read(head, sizeof(head));
        read += static_cast<std::size_t>(in.gcount());
      }
    }
    benchmark::DoNotOptimize(read);
  }
}
BENCHMARK(BM_HeaderFloor)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--pairs") pairs = std::stoi(argv[i + 1]);
  }
  std::printf("making a %d-pair flight index ...\n", pairs);
  MakeFlight();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();

  // The summary the issue asks for, from fresh timings in this run.
  auto start = std::chrono::steady_clock::now();
  const flue::io::FlightReport report = RunCheck();
  const double check_s = flue::SecondsSince(start);
  start = std::chrono::steady_clock::now();
  const int sample = std::min(100, pairs);
  for (int i = 0; i < sample; ++i) {
    const std::int64_t t = 1'700'000'000'000'000'000LL + i * 100'000'000LL;
    const cv::Mat image = cv::imread(
        (flight / "mav0/cam0/data" / (std::to_string(t) + ".png")).string(), cv::IMREAD_UNCHANGED);
    benchmark::DoNotOptimize(image.data);
  }
  const double decode_all_s = flue::SecondsSince(start) / sample * 2.0 * pairs;
  std::printf("\nflue check, %d stereo pairs (%zu images, %zu poses): %.2f s (goal < 5 s: %s)\n",
              pairs, 2 * static_cast<std::size_t>(pairs), report.poses, check_s,
              check_s < 5 ? "met" : "MISSED");
  std::printf("peer, decoding every image with cv::imread (scaled from %d): %.1f s, ratio %.0fx\n",
              sample, decode_all_s, decode_all_s / check_s);
  fs::remove_all(flight);
  return check_s < 5 ? 0 : 1;
}
