#pragma once
// Wall-clock stage timings (steady clock, milliseconds).
#include <chrono>

namespace popslam {

/// Milliseconds since t0 on the steady clock.
inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace popslam
