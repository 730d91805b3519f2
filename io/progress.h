#pragma once

// The one way long work reports progress and is asked to stop. Library code never
// prints; the CLI turns these calls into a bar (terminal) or plain lines.

#include <cstddef>
#include <functional>
#include <string_view>

namespace flue {

struct Progress {
  std::string_view stage;  // short name of the current step, e.g. "image headers"
  std::size_t done = 0;    // units finished in this stage
  std::size_t total = 0;   // units in this stage; 0 when unknown
};

// Returns false to ask the work to stop; the work then throws flue::Cancelled.
using ProgressCallback = std::function<bool(const Progress&)>;

// Calls `callback` (if set) and throws flue::Cancelled when it asks to stop.
void ReportProgress(const ProgressCallback& callback, const Progress& progress);

}  // namespace flue
