#pragma once

// A pool of threads that encode and write images, fed through a bounded queue so
// that reading a recording never waits on PNG compression and memory stays at
// about `max_queued` images whatever the recording's length.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace flue::import {

class ImageWriterPool {
 public:
  // threads >= 1; png_level 0 (fastest) .. 9 (smallest), all lossless.
  ImageWriterPool(int threads, int png_level, std::size_t max_queued);
  ~ImageWriterPool();  // joins; errors not collected by Finish are dropped
  ImageWriterPool(const ImageWriterPool&) = delete;
  ImageWriterPool& operator=(const ImageWriterPool&) = delete;

  // Queue `pixels` to be written to `path` as PNG (blocks while the queue is full).
  void WritePng(std::string path, cv::Mat pixels);
  // Queue bytes already encoded.
  void WriteBytes(std::string path, std::vector<std::uint8_t> bytes);
  // Waits for everything queued; throws the first failure (flue::IoError naming the file).
  void Finish();

 private:
  struct Job {
    std::string path;
    cv::Mat pixels;
    std::vector<std::uint8_t> bytes;
  };
  void Push(Job job);
  void Work();

  int png_level_;
  std::size_t max_queued_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> queue_;
  std::size_t busy_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;
};

}  // namespace flue::import
