// Wall-clock seconds for the statistics of results.
#pragma once

#include <chrono>

namespace sightline {

/// Seconds elapsed since t0 (steady clock).
[[nodiscard]] inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace sightline
