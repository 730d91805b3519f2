#pragma once

// Runs an external program (COLMAP) the way STYLE.md rule 4 asks: from an argv
// vector (no shell), in its own process group so that cancelling stops it and
// every child it started, with stdout and stderr appended to a log file line by
// line. On Linux the child also dies with the parent (PR_SET_PDEATHSIG), so a
// killed flue leaves no COLMAP running on.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace flue::io {

struct ProcessOptions {
  std::vector<std::string> argv;  // argv[0]: the program; looked up in PATH without a '/'
  std::string log_path;           // output appended here (created); empty: discarded
  double poll_s = 0.2;            // how often keep_going is asked while the program is silent
  double grace_s = 5.0;           // after SIGTERM, wait this long before SIGKILL
};

struct ProcessResult {
  int exit_code = -1;     // the program's exit status; -1 when a signal ended it
  int signal = 0;         // the signal that ended it, 0 if none
  double seconds = 0;     // wall-clock time
  std::string last_line;  // the last non-empty line it printed (for error messages)
  bool ok() const { return exit_code == 0; }
};

// Each output line (without the newline) as it arrives.
using OutputLineCallback = std::function<void(std::string_view line)>;
// Asked after each line and every poll_s; false stops the program.
using KeepGoingCallback = std::function<bool()>;

// Searches PATH like execvp; the full path, or empty when there is none.
std::string FindProgram(const std::string& name);

// Runs the program to its end. Throws flue::InputError when the program is not
// found or cannot be executed, flue::IoError when the log cannot be written or
// the process not started, flue::Cancelled after stopping it because keep_going
// said so (the process group is sent SIGTERM, then SIGKILL after grace_s).
ProcessResult RunProcess(const ProcessOptions& options, const OutputLineCallback& on_line = {},
                         const KeepGoingCallback& keep_going = {});

}  // namespace flue::io
