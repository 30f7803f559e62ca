#pragma once
// Wall-clock time as pdrig records it: ns since the Unix epoch (UTC) in files, ISO 8601
// in JSON and messages.

#include <cstdint>
#include <string>

namespace pdrig::daq {

/// Current UTC time in ns since the Unix epoch.
std::int64_t utc_now_ns();
/// ISO 8601 with nanoseconds and a Z suffix, e.g. "2026-12-12T07:47:00.000000000Z".
std::string format_utc(std::int64_t utc_ns);

}  // namespace pdrig::daq
