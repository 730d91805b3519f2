#pragma once

// flue-review's "Find suggestions": pipeline::SuggestIntoProject on the
// project's wall in a thread of its own (its own database connection; the
// project is WAL, so the window keeps reading and writing meanwhile), with
// progress and cancel. The window polls it once a frame.

#include <atomic>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "pipeline/suggest_job.h"

namespace flue::review {

class SuggestRunner {
 public:
  SuggestRunner() = default;
  SuggestRunner(const SuggestRunner&) = delete;
  SuggestRunner& operator=(const SuggestRunner&) = delete;
  ~SuggestRunner();  // cancels a run and waits for it

  // Starts a run on `project_path` (false while one runs).
  bool Start(const std::string& project_path, pipeline::SuggestOptions options = {});
  bool running() const { return running_; }
  // Blocks of the wall done and in all (0 before the scan knows).
  std::size_t done() const { return done_; }
  std::size_t total() const { return total_; }
  void Cancel() { cancel_ = true; }
  // Once a run has ended: what it did ("12 suggestions stored, ...") or why
  // it failed, and whether it succeeded; nullopt while running or when the
  // result was taken already.
  struct Outcome {
    bool ok = false;
    std::string message;
  };
  std::optional<Outcome> Take();

 private:
  std::thread thread_;
  std::atomic<bool> running_{false}, cancel_{false};
  std::atomic<std::size_t> done_{0}, total_{0};
  std::mutex mutex_;
  std::optional<Outcome> outcome_;
};

}  // namespace flue::review
