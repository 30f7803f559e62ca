#pragma once
// The daemon's monotonic time in seconds, for ages, timeouts and rates (never for
// timestamps in files: those are UTC, daq/utc_time.hpp).

#include <chrono>

namespace pdrig::app::server {

inline double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace pdrig::app::server
