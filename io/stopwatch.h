#pragma once

// Wall-clock seconds for the per-stage times flue reports (summaries, benches).

#include <chrono>

namespace flue {

using SteadyClock = std::chrono::steady_clock;

inline double SecondsSince(SteadyClock::time_point start) {
  return std::chrono::duration<double>(SteadyClock::now() - start).count();
}

}  // namespace flue
