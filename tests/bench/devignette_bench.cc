// Devignetting speed. Goals (devignetting issue): estimation <= 1 s per camera;
// applying the gain map >= 200 MB/s (the recording rate). Peer in the same run:
// OpenCV's cv::multiply of the image by a 3-channel float gain. Then the whole
// flight-level estimate (`flue devignette`: observations, 8 rounds of fits for
// every camera and channel) on FLIGHT with its COLMAP model, or on a simulated
// mock-up flight and its fast map when none is given (about 30 s to make).
//
//   build/tests/bench/flue_bench_devignette [FLIGHT MODEL_DIR]

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>

#include <opencv2/core.hpp>

#include "io/dataset.h"
#include "io/stopwatch.h"
#include "pipeline/devignette_job.h"
#include "pipeline/fast_job.h"
#include "reconstruction/fast_map.h"
#include "reconstruction/vignetting.h"
#include "simulation/simulator.h"

namespace {

using Clock = std::chrono::steady_clock;
}  // namespace

int main(int argc, char** argv) {
  const int w = 1920, h = 1200;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(0, w - 1), uy(0, h - 1), noise(0.97, 1.03);
  std::vector<flue::recon::VignettingObservation> obs;
  for (int i = 0; i < 32000; ++i) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    const double r2 = ((p - Eigen::Vector2d(960, 600)) / 1131.0).squaredNorm();
    obs.push_back({p, noise(rng) / (1 - 0.3 * r2 + 0.06 * r2 * r2)});
  }
  auto start = Clock::now();
  const flue::recon::VignettingModel model = flue::recon::FitVignetting(w, h, obs, {});
  const double fit_s = flue::SecondsSince(start);
  std::printf("estimation, 32000 observations, 1920x1200: %.3f s (goal <= 1 s: %s)\n", fit_s,
              fit_s <= 1 ? "met" : "MISSED");

  cv::Mat image(h, w, CV_8UC3), out;
  cv::randu(image, 0, 255);
  const int runs = 50;
  start = Clock::now();
  for (int i = 0; i < runs; ++i) model.Apply(image, out);
  const double mb_s = runs * image.total() * image.elemSize() / 1e6 / flue::SecondsSince(start);
  cv::Mat gain3, peer;
  cv::merge(std::vector<cv::Mat>(3, model.GainMap()), gain3);
  start = Clock::now();
  for (int i = 0; i < runs; ++i) cv::multiply(image, gain3, peer, 1.0, CV_8UC3);
  const double peer_mb_s =
      runs * image.total() * image.elemSize() / 1e6 / flue::SecondsSince(start);
  std::printf("apply: %.0f MB/s (goal >= 200 MB/s: %s); peer cv::multiply %.0f MB/s, ratio %.2f\n",
              mb_s, mb_s >= 200 ? "met" : "MISSED", peer_mb_s, mb_s / peer_mb_s);

  // The flight level.
  namespace fs = std::filesystem;
  flue::io::DatasetOptions d;
  flue::pipeline::DevignetteOptions o;
  const fs::path scratch = fs::temp_directory_path() / "flue_bench_devignette";
  if (argc == 3) {
    d.root = argv[1];
    o.model_dir = argv[2];
  } else {
    fs::remove_all(scratch);
    flue::sim::SimulateOptions s;
    s.out_dir = (scratch / "flight").string();
    s.width = 640;
    s.height = 400;
    s.mesh_spacing_m = 0;
    flue::sim::Simulate(s);
    d.root = s.out_dir;
    const flue::io::Dataset flight = flue::io::LoadDataset(d);
    flue::pipeline::RunFastJob(flight, (scratch / "fast").string(), {});
    o.model_dir = (scratch / "fast" / "sparse").string();
  }
  const flue::io::Dataset flight = flue::io::LoadDataset(d);
  const flue::pipeline::FlightVignetting v =
      flue::pipeline::Devignette(flight, (scratch / "out").string(), o);
  const flue::pipeline::DevignetteSummary& r = v.summary;
  const double per_camera_s = r.seconds_fit / static_cast<double>(r.cameras.size());
  std::printf(
      "flight level (%s): %zu observations of %zu points; observations %.2f s, fit %.2f s for "
      "%zu cameras (%d rounds, the camera-channel fits on all cores): %.2f s per camera (goal "
      "<= 1 s: %s); colour distance %.1f -> %.1f\n",
      d.root.c_str(), r.observations, r.points, r.seconds_observations, r.seconds_fit,
      r.cameras.size(), o.reference_rounds, per_camera_s, per_camera_s <= 1 ? "met" : "MISSED",
      r.median_distance_before, r.median_distance_after);
  fs::remove_all(scratch / "out");
  return fit_s <= 1 && mb_s >= 200 && per_camera_s <= 1 ? 0 : 1;
}
