#include "import/image_writer.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "import/png_encoder.h"
#include "io/error.h"

namespace flue::import {

ImageWriterPool::ImageWriterPool(int threads, int png_level, std::size_t max_queued)
    : png_level_(png_level), max_queued_(std::max<std::size_t>(1, max_queued)) {
  for (int i = 0; i < std::max(1, threads); ++i) threads_.emplace_back([this] { Work(); });
}

ImageWriterPool::~ImageWriterPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void ImageWriterPool::WritePng(std::string path, cv::Mat pixels) {
  Push({std::move(path), std::move(pixels), {}});
}

void ImageWriterPool::WriteBytes(std::string path, std::vector<std::uint8_t> bytes) {
  Push({std::move(path), {}, std::move(bytes)});
}

void ImageWriterPool::Push(Job job) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return queue_.size() < max_queued_ || error_; });
  if (error_) std::rethrow_exception(error_);
  queue_.push_back(std::move(job));
  changed_.notify_all();
}

void ImageWriterPool::Finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return (queue_.empty() && busy_ == 0) || error_; });
  if (error_) std::rethrow_exception(error_);
}

void ImageWriterPool::Work() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    changed_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping
    Job job = std::move(queue_.front());
    queue_.pop_front();
    ++busy_;
    changed_.notify_all();
    lock.unlock();
    std::exception_ptr failure;
    try {
      if (!job.pixels.empty()) {
        job.bytes = EncodePng(job.pixels, png_level_);
      }
      std::FILE* f = std::fopen(job.path.c_str(), "wb");
      const bool ok =
          f && std::fwrite(job.bytes.data(), 1, job.bytes.size(), f) == job.bytes.size();
      const int saved = errno;
      if (f && std::fclose(f) != 0)
        throw IoError(job.path + ": cannot write: " + std::strerror(errno));
      if (!ok) throw IoError(job.path + ": cannot write: " + std::strerror(saved));
    } catch (...) {
      failure = std::current_exception();
    }
    lock.lock();
    --busy_;
    if (failure && !error_) error_ = failure;
    changed_.notify_all();
  }
}

}  // namespace flue::import
