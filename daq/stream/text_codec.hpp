#pragma once
// Plain text line mode, version 1 (docs/stream-protocol.md): one header line
//   pdrig-text 1 sensor=<id> rate_hz=<Hz> [axes=x,y,z] [t0_utc_ns=<ns>]
// then one line per frame "t,ax,ay,az" (t in s since t0, values in m/s^2), control
// lines "!{json}" and comment lines "#...". The decoder takes a byte buffer and the
// header seen so far, returns complete | need_more | malformed and does no I/O.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "daq/stream/frame_codec.hpp"

namespace pdrig::daq::stream {

inline constexpr std::size_t max_text_line_bytes = 1024;

struct TextHeader {
  int version = 1;
  std::string sensor_id;
  double sample_rate_hz = 0;
  std::vector<std::string> axes{"x", "y", "z"};
  std::optional<std::int64_t> t0_utc_ns;  ///< absent: the receiver uses its arrival time
};

enum class TextItemKind { header, sample, control, skip };

struct TextItem {
  TextItemKind kind = TextItemKind::skip;
  TextHeader header;                ///< kind == header
  double t_s = 0;                   ///< kind == sample: time since t0 [s]
  std::uint64_t sample_index = 0;   ///< round(t_s * rate_hz)
  float values[3] = {0, 0, 0};      ///< m/s^2, header.axes.size() of them
  std::string control_json;         ///< kind == control
};

struct TextDecodeResult {
  DecodeStatus status = DecodeStatus::need_more;
  std::size_t consumed = 0;  ///< complete and malformed: the line with its terminator
  std::string error;
};

/// Decodes the first line of `bytes`. Before the header (`header == nullptr`) only a
/// header line, comments and blank lines are accepted. A line longer than
/// max_text_line_bytes is malformed (consumed up to its end or the whole buffer).
TextDecodeResult decode_text_line(std::span<const char> bytes, const TextHeader* header,
                                  TextItem& out);

/// Header line (with "\n") for `h`.
std::string encode_text_header(const TextHeader& h);
/// One sample line with shortest round-trip formatting: floats parse back bit-exact.
void encode_text_sample(double t_s, std::span<const float> values, std::string& out);

}  // namespace pdrig::daq::stream
