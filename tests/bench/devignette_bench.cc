// Devignetting speed. Goals (devignetting issue): estimation <= 1 s per camera;
// applying the gain map >= 200 MB/s (the recording rate). Peer in the same run:
// OpenCV's cv::multiply of the image by a 3-channel float gain.
//
//   build/tests/bench/flue_bench_devignette

#include <chrono>
#include <cstdio>
#include <random>

#include <opencv2/core.hpp>

#include "io/stopwatch.h"
#include "reconstruction/vignetting.h"

namespace {

using Clock = std::chrono::steady_clock;
}  // namespace

int main() {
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
  return fit_s <= 1 && mb_s >= 200 ? 0 : 1;
}
