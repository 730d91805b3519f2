// `flue fast` at the paper's scale (Nieuwenhuisen et al.: 43,463 vertices and
// 80,980 textured faces from the mock-up, 5:30 min on a 4-core laptop; goal here
// <= 30 s on this 2-core machine): the simulated mock-up flight at 960x600 gives
// a mesh of that size. The whole job as the CLI runs it (load the flight, map,
// bundle adjustment, mesh, texture, write every output), per stage, each run.
// Peer in the same run: decoding every image of the flight once (the floor of
// any reconstruction that reads it).
//
//   build/tests/bench/flue_bench_fast [--size WxH] [--runs N]
//
// Issue 26's scaling mode: the industrial chimney flown for each number of
// stereo pairs given (0: the whole helix up the preset's section; simulated
// once into the cache folder and reused), one
// job each, and the time per keyframe of each against the shortest flight's
// (goal: <= 1.3x from the shortest to the longest), with the ATE and peak RSS.
//
//   build/tests/bench/flue_bench_fast --pairs 300,1000,2100 [--size 1920x1200]
//       [--preset industrial] [--speed 0.3] [--cache DIR]
// (the industrial section holds ~540 pairs at the default 1.5 m/s; 2,100 pairs
// need about 0.38 m/s.)

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "io/dataset.h"
#include "io/pose_file.h"
#include "io/stopwatch.h"
#include "pipeline/fast_job.h"
#include "reconstruction/fast_map.h"
#include "simulation/simulator.h"

namespace {

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024;  // kB on Linux
}

// Issue 26's scaling mode (see the top of the file).
int Scaling(const std::vector<int>& pairs, const std::string& preset, int width, int height,
            double speed_mps, const std::filesystem::path& cache) {
  using namespace flue;
  std::vector<double> per_keyframe;
  for (const int n : pairs) {
    sim::SimulateOptions s;
    s.preset = preset;
    s.frames = n;
    s.width = width;
    s.height = height;
    s.speed_mps = speed_mps;  // 0: the preset's
    const std::filesystem::path flight_dir =
        cache / (preset + "_" + std::to_string(n) + "_" + std::to_string(width) + "x" +
                 std::to_string(height) + (speed_mps > 0 ? "_" + std::to_string(speed_mps) : ""));
    if (!std::filesystem::exists(flight_dir / "summary.json")) {
      std::filesystem::remove_all(flight_dir);
      s.out_dir = flight_dir.string();
      const auto t = std::chrono::steady_clock::now();
      sim::Simulate(s);
      std::printf("simulated %s in %.0f s (cached for the next run)\n", flight_dir.c_str(),
                  SecondsSince(t));
    }
    io::DatasetOptions d;
    d.root = flight_dir.string();
    const auto t = std::chrono::steady_clock::now();
    const io::Dataset flight = io::LoadDataset(d);
    pipeline::FastJobOptions job;
    job.truth = io::ReadPoseFile((flight_dir / "ground_truth/trajectory.csv").string());
    const pipeline::FastModel model = pipeline::BuildFastModel(flight, job);
    const std::string out = (cache / ("out_" + std::to_string(n))).string();
    pipeline::WriteFastOutputs(out, flight, model);
    const double total = SecondsSince(t);
    const pipeline::FastJobSummary& o = model.summary;
    const recon::FastMapSummary& m = o.map;
    per_keyframe.push_back(total / static_cast<double>(std::max<std::size_t>(1, m.keyframes)));
    std::printf(
        "%zu pairs at %dx%d: %.1f s (stereo %.1f, matching %.1f, bundle %.1f, texture %.1f), %zu "
        "keyframes, %.3f s per keyframe (%.2f x the shortest flight's), ATE %.2f mm, peak RSS "
        "%.0f MB so far\n",
        m.pairs, width, height, total, m.seconds_features, m.seconds_matching, m.seconds_bundle,
        o.seconds_texture, m.keyframes, per_keyframe.back(),
        per_keyframe.back() / per_keyframe.front(), 1000 * o.refined_ate_m.value_or(0),
        PeakRssMb());
    std::filesystem::remove_all(out);
  }
  const double growth = per_keyframe.back() / per_keyframe.front();
  std::printf("time per keyframe, longest / shortest flight: %.2f (goal <= 1.3: %s)\n", growth,
              growth <= 1.3 ? "met" : "MISSED");
  return growth <= 1.3 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace flue;
  sim::SimulateOptions s;
  s.preset = "mockup";
  int runs = 3;
  std::vector<int> pairs;
  std::string preset = "industrial";
  double speed_mps = 0;
  std::filesystem::path cache = std::filesystem::temp_directory_path() / "flue_bench_fast_cache";
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--size") std::sscanf(argv[i + 1], "%dx%d", &s.width, &s.height);
    if (a == "--runs") runs = std::max(1, std::stoi(argv[i + 1]));
    if (a == "--preset") preset = argv[i + 1];
    if (a == "--cache") cache = argv[i + 1];
    if (a == "--speed") speed_mps = std::stod(argv[i + 1]);
    if (a == "--pairs") {
      std::stringstream list(argv[i + 1]);
      for (std::string item; std::getline(list, item, ',');) pairs.push_back(std::stoi(item));
    }
  }
  if (!pairs.empty()) return Scaling(pairs, preset, s.width, s.height, speed_mps, cache);
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() / "flue_bench_fast";
  std::filesystem::remove_all(tmp);
  s.out_dir = (tmp / "flight").string();
  s.mesh_spacing_m = 0;
  const sim::SimulateSummary flown = sim::Simulate(s);
  std::printf("mock-up flight: %d stereo pairs at %dx%d, %.1f s of flight\n", flown.stereo_pairs,
              s.width, s.height, flown.duration_s);
  const io::Trajectory truth = io::ReadPoseFile(s.out_dir + "/ground_truth/trajectory.csv");

  std::vector<double> totals;
  double decode_s = 0;
  for (int run = 0; run < runs; ++run) {
    // The peer: every image of the flight decoded once.
    io::DatasetOptions d;
    d.root = s.out_dir;
    const io::Dataset headers = io::LoadDataset(d);
    auto t = std::chrono::steady_clock::now();
    std::size_t images = 0;
    for (const io::CameraStream& camera : headers.cameras)
      for (std::size_t i = 0; i < camera.frames.size(); ++i, ++images)
        if (camera.frames.Load(i).empty()) return 1;
    const double decode = SecondsSince(t);

    const std::string out = (tmp / ("out" + std::to_string(run))).string();
    t = std::chrono::steady_clock::now();
    const io::Dataset flight = io::LoadDataset(d);
    const recon::FastMap map = recon::BuildFastMap(flight, {});
    const double map_s = SecondsSince(t);
    pipeline::FastJobOptions job;
    job.truth = truth;
    const pipeline::FastModel model = pipeline::FinishFastModel(flight, map, job);
    pipeline::WriteFastOutputs(out, flight, model);
    const pipeline::FastJobSummary& o = model.summary;
    const double total = SecondsSince(t);
    const recon::FastMapSummary& m = map.summary;
    double bundle_passes = 0;
    std::string passes;
    for (const recon::BundlePass& p : m.bundle.passes) {
      bundle_passes += p.seconds;
      char text[96];
      std::snprintf(text, sizeof text, "%s%s %.1f", passes.empty() ? "" : ", ", p.name.c_str(),
                    p.seconds);
      passes += text;
    }
    std::printf(
        "run %d: %.1f s whole job (stereo %.1f, matching %.1f, bundle %.1f [%s], mesh + texture + "
        "outputs %.1f); %zu keyframes, %zu vertices, %zu faces (%zu textured), ATE %.1f -> "
        "%.1f mm; decoding the flight's %zu images: %.1f s, ratio %.1f\n",
        run + 1, total, m.seconds_features, m.seconds_matching, m.seconds_bundle, passes.c_str(),
        total - map_s, m.keyframes, o.mesh_vertices, o.mesh_faces, o.textured_faces,
        1000 * o.onboard_ate_m.value_or(0), 1000 * o.refined_ate_m.value_or(0), images, decode,
        total / decode);
    totals.push_back(total);
    decode_s = decode;
  }
  std::sort(totals.begin(), totals.end());
  const double median = totals[totals.size() / 2];
  std::printf(
      "flue fast, paper scale: median %.1f s of %d runs (fastest %.1f), %.1f x decoding the "
      "flight (goal <= 30 s: %s)\n",
      median, runs, totals.front(), median / decode_s, median <= 30 ? "met" : "MISSED");
  std::filesystem::remove_all(tmp);
  return median <= 30 ? 0 : 1;
}
