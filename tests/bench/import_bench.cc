// flue import on a generated recording of 1920x1200 stereo images (ROS 2 MCAP,
// or a ROS 1 bag written by rosbag_storage), beside `cp` of the same file in the
// same run (both from the page cache, as the recording was just written; both
// end with sync). Peak RSS is the process's (the writer holds one chunk). Run by hand:
//   build/tests/bench/flue_bench_import [--pairs 64] [--encoding bayer_rggb8|mono8|rgb8]
//                                       [--format mcap|ros1] [--gb 2 (sets --pairs)]
//                                       [--compression none|zstd|lz4] [--threads 0 (one per core)]
//                                       [--png-level 0]
//                                       [--dir DIR]

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include <opencv2/core.hpp>
#include <sys/resource.h>

#include "pipeline/import_job.h"
#include "tests/bench/ros1_bench_writer.h"
#include "tests/import/mcap_test_writer.h"

namespace {

namespace fs = std::filesystem;
using flue::import::testing::Compression;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// A wall-like picture: bricks of varying brightness, mortar joints, sensor noise.
cv::Mat Picture(int width, int height, int channels, int seed) {
  cv::Mat img(height, width, CV_8UC(channels));
  cv::RNG rng(seed);
  for (int r = 0; r < height; ++r) {
    auto* p = img.ptr<std::uint8_t>(r);
    for (int c = 0; c < width * channels; ++c) {
      const int x = c / channels + seed * 7, row = r / 40;
      const bool joint = r % 40 < 3 || (x + row * 60) % 120 < 3;
      const int brick = 90 + ((x + row * 60) / 120 * 37 + row * 11) % 80;
      p[c] =
          static_cast<std::uint8_t>(std::clamp((joint ? 40 : brick) + rng.uniform(-4, 5), 0, 255));
    }
  }
  return img;
}

}  // namespace

int main(int argc, char** argv) {
  int pairs = 64, threads = 0, level = 0;
  std::string encoding = "bayer_rggb8", compression = "none", dir = "", format = "mcap";
  double gb = 0;
  bool keep = false;
  for (int i = 1; i < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--keep") {
      keep = true;
      --i;
      continue;
    }
    const std::string value = i + 1 < argc ? argv[i + 1] : "";
    if (flag == "--pairs")
      pairs = std::stoi(value);
    else if (flag == "--encoding")
      encoding = value;
    else if (flag == "--compression")
      compression = value;
    else if (flag == "--threads")
      threads = std::stoi(value);
    else if (flag == "--png-level")
      level = std::stoi(value);
    else if (flag == "--dir")
      dir = value;
    else if (flag == "--format")
      format = value;
    else if (flag == "--gb")
      gb = std::stod(value);
    else
      return std::fprintf(stderr, "unknown flag %s\n", flag.c_str()), 2;
  }
  const fs::path root =
      dir.empty() ? fs::temp_directory_path() / "flue_bench_import" : fs::path(dir);
  fs::remove_all(root);
  fs::create_directories(root);
  const std::string mcap = (root / (format == "ros1" ? "rec.bag" : "rec.mcap")).string();
  flue::import::testing::McapWriterOptions options;
  options.compression = compression == "zstd"  ? Compression::kZstd
                        : compression == "lz4" ? Compression::kLz4
                                               : Compression::kNone;
  options.chunk_bytes = 4 << 20;
  const int channels = encoding == "rgb8" ? 3 : 1;
  if (gb > 0) pairs = static_cast<int>(gb * 1e9 / (2.0 * 1920 * 1200 * channels));
  auto start = std::chrono::steady_clock::now();
  if (format == "ros1") {
    const cv::Mat pictures[2] = {Picture(1920, 1200, channels, 1),
                                 Picture(1920, 1200, channels, 2)};
    flue::bench::WriteBenchBag(mcap, pairs, pictures, encoding, compression);
  } else {
    flue::import::testing::McapTestWriter w(mcap, options);
    const std::uint16_t cam[2] = {w.AddChannel("/cam0/image_raw", "sensor_msgs/msg/Image"),
                                  w.AddChannel("/cam1/image_raw", "sensor_msgs/msg/Image")};
    const std::uint16_t imu = w.AddChannel("/imu", "sensor_msgs/msg/Imu");
    const cv::Mat pictures[2] = {Picture(1920, 1200, channels, 1),
                                 Picture(1920, 1200, channels, 2)};
    const double gyro[3] = {0, 0, 0.1}, accel[3] = {0, 0, 9.81};
    for (int i = 0; i < pairs; ++i) {
      const std::int64_t t = 1'000'000'000'000 + i * 100'000'000ll;
      for (int k = 0; k < 20; ++k)
        w.AddMessage(imu, t + k * 5'000'000,
                     flue::import::testing::ImuMessage(t + k * 5'000'000, gyro, accel));
      for (int c = 0; c < 2; ++c)
        w.AddMessage(cam[c], t + c * 1000,
                     flue::import::testing::ImageMessage(t + c * 1000, pictures[c], encoding));
    }
    w.Finish();
  }
  const double mb = fs::file_size(mcap) / 1e6;
  std::printf("recording   %.0f MB (%s, %d pairs of 1920x1200 %s, %s chunks) written in %.1f s\n",
              mb, format.c_str(), pairs, encoding.c_str(), compression.c_str(), Seconds(start));
  start = std::chrono::steady_clock::now();
  std::system("sync");
  const std::string cp = "cp '" + mcap + "' '" + (root / "copy").string() + "' && sync";
  if (std::system(cp.c_str()) != 0) return 1;
  const double cp_s = Seconds(start);
  fs::remove(root / "copy");
  flue::pipeline::ImportJobOptions job;
  job.encoder_threads = threads;
  job.png_compression = level;
  start = std::chrono::steady_clock::now();
  flue::pipeline::ListRecording(mcap, job);  // the reading pass alone: records, chunks, CRCs
  const double list_s = Seconds(start);
  start = std::chrono::steady_clock::now();
  const auto s = flue::pipeline::RunImportJob(mcap, (root / "flight").string(), job);
  std::system("sync");
  const double import_s = Seconds(start);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("cp          %.2f s  %.0f MB/s\n", cp_s, mb / cp_s);
  std::printf("reading     %.2f s  %.0f MB/s  (flue import --list: the pass without decoding)\n",
              list_s, mb / list_s);
  std::printf(
      "flue import %.2f s  %.0f MB/s  (%.2fx cp's time; %zu + %zu frames, %zu IMU rows, "
      "%d encoder threads (0: one per core), PNG level %d, peak RSS %.0f MB; %.2f s before "
      "sync)\n",
      import_s, mb / import_s, import_s / cp_s, s.frames0, s.frames1, s.imu_rows, threads, level,
      usage.ru_maxrss / 1024.0, s.seconds);
  const double rss_mb = usage.ru_maxrss / 1024.0;
  std::printf("goal        >= 150 MB/s with <= 500 MB RSS: %s (%.0f MB/s, %.0f MB)\n",
              mb / import_s >= 150 && rss_mb <= 500 ? "met" : "NOT met", mb / import_s, rss_mb);
  if (!keep) fs::remove_all(root);
  return 0;
}
