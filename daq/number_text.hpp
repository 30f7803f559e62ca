#pragma once
// Numbers in error messages and notes across daq/ (importers, reader, writer).

#include <charconv>
#include <string>

namespace pdrig::daq::detail {

/// Up to 9 significant digits, so 0.15 - 1e-17 prints as 0.15 (for messages and notes).
inline std::string format_number(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);
  return std::string(buf, r.ptr);
}

}  // namespace pdrig::daq::detail
