// Simulator speed: stereo pairs per second at 960x600 and 1920x1200 on this
// machine (goal: >= 20 pairs/s at 960x600), and the whole sample flight
// (about 300 pairs at 960x600, goal < 30 s). Peer in the same run: writing the
// same images as PNG (the I/O floor of a recording at that size). Rates are the best of 3
// runs, with their median.
//
//   build/tests/bench/flue_bench_simulate [--pairs N]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "io/stopwatch.h"
#include "simulation/chimney.h"
#include "simulation/flight_path.h"
#include "simulation/renderer.h"
#include "simulation/rig.h"
#include "simulation/simulator.h"

namespace {

using Clock = std::chrono::steady_clock;
// Each rate is measured this many times: this machine is shared, and other tenants only ever
// slow a run down, so the best run is the machine's rate (the median is printed beside it).
constexpr int kRepeats = 3;

struct Rate {
  double best = 0, median = 0;
};
struct Rates {
  Rate render_pairs_per_s, png_pairs_per_s;
};

Rate Summarise(std::vector<double> rates) {
  std::sort(rates.begin(), rates.end());
  return {rates.back(), rates[rates.size() / 2]};
}

Rates Measure(const std::string& preset, int width, int height, int pairs) {
  using namespace flue::sim;
  const Chimney chimney(PresetParams(preset), GenerateDefects(PresetParams(preset), 9, 1));
  const auto rig = SimulatedRig({width, height, 0.2, 10});
  const auto vignetting = SimulatedVignetting(rig);
  HelixOptions helix;
  helix.vertical_fov_rad = VerticalFovRad(rig[0].camera);
  const HelixPath path(chimney, helix);
  std::vector<RayTable> rays;
  std::vector<cv::Mat> gains;
  for (int c = 0; c < 2; ++c) {
    rays.emplace_back(rig[c].camera);
    gains.push_back(vignetting[c].GainImage(width, height));
  }
  ImageFormation formation;
  std::vector<double> render, png;
  // Images reused, as flue simulate reuses them: the linear ones from pair to pair, the
  // sensor images (all kept for the PNG peer) from run to run.
  std::vector<cv::Mat> linear(2), images(2 * static_cast<std::size_t>(pairs));
  for (int repeat = 0; repeat < kRepeats; ++repeat) {
    const auto start = Clock::now();
    for (int i = 0; i < pairs; ++i) {
      for (int c = 0; c < 2; ++c) {
        const Eigen::Isometry3d body_from_cam = rig[c].cam_from_body.inverse();
        const PoseAt pose = [&](double dt) {
          return path.WorldFromBody(i * 0.1 + dt) * body_from_cam;
        };
        RenderLinear(chimney, rays[c], pose, formation, gains[c], &linear[c]);
        ToSensorImage(linear[c], formation, i * 2 + c, &images[2 * i + c]);
      }
    }
    render.push_back(pairs / flue::SecondsSince(start));
    const auto png_start = Clock::now();
    std::vector<uchar> buffer;
    for (const cv::Mat& image : images) cv::imencode(".png", image, buffer);
    png.push_back(pairs / flue::SecondsSince(png_start));
  }
  return {Summarise(render), Summarise(png)};
}

}  // namespace

int main(int argc, char** argv) {
  int pairs = 20;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--pairs") pairs = std::stoi(argv[i + 1]);
  }
  bool met = true;
  for (const auto& [w, h] : {std::pair{960, 600}, std::pair{1920, 1200}}) {
    for (const char* preset : {"mockup", "industrial"}) {
      const int n = w > 1000 ? std::max(2, pairs / 4) : pairs;
      const Rates r = Measure(preset, w, h, n);
      const double rate = r.render_pairs_per_s.best;
      std::printf(
          "%-10s %4dx%-4d render %6.1f pairs/s (median %5.1f), PNG encoding %6.1f pairs/s (median "
          "%5.1f), ratio %.2f%s\n",
          preset, w, h, rate, r.render_pairs_per_s.median, r.png_pairs_per_s.best,
          r.png_pairs_per_s.median, rate / r.png_pairs_per_s.best,
          w == 960 ? (rate >= 20 ? "  (goal >= 20: met)" : "  (goal >= 20: MISSED)") : "");
      if (w == 960) met = met && rate >= 20;
    }
  }
  flue::sim::SimulateOptions options;
  options.preset = "industrial";
  options.out_dir = (std::filesystem::temp_directory_path() / "flue-bench-simulate").string();
  std::filesystem::remove_all(options.out_dir);
  options.frames = 300;
  const auto start = Clock::now();
  flue::sim::Simulate(options);
  const double sample_s = flue::SecondsSince(start);
  std::filesystem::remove_all(options.out_dir);
  std::printf(
      "sample flight (industrial, 300 pairs, 960x600, with mesh and ground truth): %.1f s (goal < "
      "30 s: %s)\n",
      sample_s, sample_s < 30 ? "met" : "MISSED");
  return met && sample_s < 30 ? 0 : 1;
}
