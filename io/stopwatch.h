#pragma once

// Wall-clock seconds for the per-stage times flue reports (summaries, benches),
// and the process's peak memory for the benchmarks' RSS goals.

#include <chrono>
#include <fstream>
#include <string>

namespace flue {

using SteadyClock = std::chrono::steady_clock;

inline double SecondsSince(SteadyClock::time_point start) {
  return std::chrono::duration<double>(SteadyClock::now() - start).count();
}

// Peak resident set size of this process (VmHWM), MB; 0 where /proc has none.
inline double PeakRssMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024;
  return 0;
}

}  // namespace flue
