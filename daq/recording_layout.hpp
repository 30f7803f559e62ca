#pragma once
// Names and constants of the HDF5 session layout (docs/recording-format.md),
// shared by the writer and the reader so the two cannot drift apart.

#include <cstdint>

namespace pdrig::daq::layout {

inline constexpr const char* format_name = "pdrig-session";
inline constexpr std::int64_t format_version = 1;
inline constexpr const char* sensors_group = "sensors";
inline constexpr const char* runs_group = "runs";
inline constexpr const char* rig_group = "rig";
inline constexpr const char* samples_dataset = "acceleration";
inline constexpr const char* gaps_dataset = "gaps";
inline constexpr std::size_t gap_reason_chars = 32;   // fixed-length, NUL-padded
inline constexpr std::size_t chunk_frames = 8192;     // rows per HDF5 chunk
// Live recordings: unfiltered chunks (written in place); smaller, because each is
// allocated, NaN-filled, in full when its first row is written.
inline constexpr std::size_t live_chunk_frames = 1024;
inline constexpr unsigned deflate_level = 4;

/// Row of the gaps table (HDF5 compound, same field names).
struct GapRow {
  std::int64_t sample_index;
  std::int64_t lost_samples;
  char reason[gap_reason_chars];
};

}  // namespace pdrig::daq::layout
