#pragma once

// Shows library progress on stderr: a redrawn bar on a terminal, a plain line
// per tenth of a stage otherwise (logs, CI). Ctrl-C asks the work to stop.

#include <chrono>
#include <string>

#include "io/progress.h"

namespace flue::app {

class ConsoleProgress {
 public:
  // Writes a bar when stderr is a terminal and `quiet` is false.
  explicit ConsoleProgress(bool quiet);
  ~ConsoleProgress();
  ConsoleProgress(const ConsoleProgress&) = delete;
  ConsoleProgress& operator=(const ConsoleProgress&) = delete;

  // The callback to hand to library options; false once Ctrl-C was pressed.
  ProgressCallback Callback();
  // Ends a bar line, if one is drawn.
  void Finish();

 private:
  bool Report(const Progress& progress);

  bool quiet_;
  bool terminal_;
  bool bar_open_ = false;
  std::string stage_;
  int last_tenth_ = -1;
  std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace flue::app
