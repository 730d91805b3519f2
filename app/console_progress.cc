#include "app/console_progress.h"

#include <atomic>
#include <csignal>
#include <cstdio>

#include <unistd.h>

namespace flue::app {

namespace {

std::atomic<bool> interrupted{false};

extern "C" void OnInterrupt(int /*signal*/) { interrupted = true; }

}  // namespace

ConsoleProgress::ConsoleProgress(bool quiet) : quiet_(quiet), terminal_(isatty(STDERR_FILENO)) {
  std::signal(SIGINT, OnInterrupt);
}

ConsoleProgress::~ConsoleProgress() {
  Finish();
  std::signal(SIGINT, SIG_DFL);
}

ProgressCallback ConsoleProgress::Callback() {
  return [this](const Progress& progress) { return Report(progress); };
}

void ConsoleProgress::Finish() {
  if (bar_open_) std::fputc('\n', stderr);
  bar_open_ = false;
}

bool ConsoleProgress::Report(const Progress& progress) {
  if (interrupted) return false;
  if (quiet_) return true;
  if (progress.stage != stage_) {
    Finish();
    stage_ = std::string(progress.stage);
    last_tenth_ = -1;
  }
  const double fraction =
      progress.total > 0 ? static_cast<double>(progress.done) / progress.total : 0.0;
  if (terminal_) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_draw_ < std::chrono::milliseconds(100) && progress.done != progress.total) {
      return true;
    }
    last_draw_ = now;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    std::fprintf(stderr, "\r%-16s [%-*s] %3d%% %zu/%zu", stage_.c_str(), kWidth,
                 std::string(filled, '#').c_str(), static_cast<int>(fraction * 100), progress.done,
                 progress.total);
    bar_open_ = true;
  } else {
    const int tenth = static_cast<int>(fraction * 10);
    if (tenth != last_tenth_) {
      std::fprintf(stderr, "%s: %d%% (%zu/%zu)\n", stage_.c_str(), tenth * 10, progress.done,
                   progress.total);
      last_tenth_ = tenth;
    }
  }
  std::fflush(stderr);
  return true;
}

}  // namespace flue::app
