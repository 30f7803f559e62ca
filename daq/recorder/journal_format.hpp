#pragma once
// The session journal (docs/recording-format.md, "Session journal"): an append-only
// file next to a live session file, SESSION.h5.journal, that is the record of truth
// of the session while it is being recorded. Each record is
//   header (32 bytes, little-endian):
//     0  char[4]  magic "PDJ1"
//     4  uint8    type (RecordType)
//     5  uint8[3] 0
//     8  uint32   sensor index (0xFFFFFFFF: none)
//    12  int64    value: samples -> stream row of the first frame; gap -> row before
//                 which it lies; run_start -> 0; run_stop -> end row; t0 -> t0_utc_ns;
//                 flush -> UTC ns of the flush
//    20  uint32   count: samples -> frames; run_stop -> run index; else 0
//    24  uint32   payload bytes
//    28  uint32   CRC-32 (daq/stream/crc32.hpp) of bytes 0..27 and of the payload
//   payload: samples -> float32 LE frames, interleaved; session, gap, run_start -> JSON.
// A record is valid only whole, with its magic and CRC; a reader stops at the first
// record that is not (the end of what reached the disk).

#include <cstddef>
#include <cstdint>

namespace pdrig::daq::recorder::journal {

inline constexpr char magic[4] = {'P', 'D', 'J', '1'};
inline constexpr std::size_t header_bytes = 32;
inline constexpr std::uint32_t no_sensor = 0xFFFFFFFFu;
/// Largest payload a reader accepts (a record beyond is taken as damage).
inline constexpr std::uint32_t max_payload_bytes = 64u << 20;
inline constexpr const char* suffix = ".journal";

enum class RecordType : std::uint8_t {
  session = 1,    ///< JSON: the SessionInfo and its sensors; the first record
  samples = 2,
  gap = 3,        ///< JSON: lost_samples, reason
  run_start = 4,  ///< JSON: the RunInfo
  run_stop = 5,
  t0 = 6,
  flush = 7,      ///< written at the end of each flush, before the fsync
};

}  // namespace pdrig::daq::recorder::journal
