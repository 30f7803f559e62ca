#pragma once
// Per-sensor stream integrity: orders incoming sample blocks by their stream sample
// index and turns every irregularity into a counter and a gap marker (reasons of
// docs/recording-format.md), so the recorded file accounts for every sample:
// - sequence_gap: samples skipped; lost_samples = index jump. Samples that arrive
//   later than their gap was declared are dropped and counted (late_dropped): the
//   gap already says they are missing, and the file stays in time order.
// - reordered: a block arrived after its successors and was put back in order
//   inside the reorder window (lost_samples 0; no sample is missing).
// - duplicate: samples already received; dropped (the part beyond is kept).
// - rate_mismatch: the stated sample rate differs from the configured one (marker once
//   per episode; samples kept, the file keeps the nominal rate).
// Samples dropped after the tracker (a full UDP queue) are marked by the recorder
// (udp_overrun), not here.
// Pure logic, no I/O, not thread-safe: one tracker per sensor, used by one thread.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace pdrig::daq::stream {

/// Why a gap marker was recorded: the `reason` of a gaps-table row
/// (docs/recording-format.md). The one list of names; the recorder, the status
/// JSON and the metrics index their counters by this enum.
enum class GapReason : std::size_t { sequence_gap, udp_overrun, duplicate, reordered, rate_mismatch, source_gap };
inline constexpr std::size_t gap_reason_count = 6;
inline constexpr std::array<const char*, gap_reason_count> gap_reason_names = {
    "sequence_gap", "udp_overrun", "duplicate", "reordered", "rate_mismatch", "source_gap"};
inline const char* gap_reason_name(GapReason r) { return gap_reason_names[static_cast<std::size_t>(r)]; }
/// Index in gap_reason_names; gap_reason_count for a name that is not in the list.
std::size_t gap_reason_index(std::string_view name);

/// A contiguous block of frames as it arrived, in m/s^2, interleaved.
struct SampleBlock {
  std::uint64_t first_sample_index = 0;
  std::int64_t first_sample_utc_ns = 0;
  double sample_rate_hz = 0;
  std::vector<float> samples;
};

/// What the recorder should do next, in order: a gap marker (placed before the next
/// recorded frame) or a block to append.
struct TrackedItem {
  bool is_gap = false;
  std::int64_t lost_samples = 0;  ///< gap only
  std::string reason;             ///< gap only
  SampleBlock block;              ///< block only
};

struct IntegrityCounters {
  std::uint64_t blocks = 0, samples = 0;            ///< accepted into the record (frames)
  std::uint64_t sequence_gaps = 0, lost_samples = 0;
  std::uint64_t duplicates = 0, duplicate_samples = 0;
  std::uint64_t reordered = 0;
  std::uint64_t late_dropped = 0, late_dropped_samples = 0;
  std::uint64_t rate_mismatches = 0;
};

class IntegrityTracker {
 public:
  /// `reorder_window_blocks`: blocks held back waiting for a missing predecessor
  /// (0 for TCP, which cannot reorder).
  IntegrityTracker(double nominal_rate_hz, std::size_t axes, std::size_t reorder_window_blocks);

  /// Feeds one block; appends what to record to `out`. Log lines for irregularities
  /// are appended to `log` (one per event).
  void push(SampleBlock block, std::vector<TrackedItem>& out, std::vector<std::string>& log);
  /// Releases held blocks (end of stream, or periodically so a lost block does not
  /// stall the record), declaring the gaps before them.
  void release(std::vector<TrackedItem>& out, std::vector<std::string>& log);

  const IntegrityCounters& counters() const { return c_; }
  std::uint64_t expected_index() const { return expected_; }
  std::size_t held_blocks() const { return held_.size(); }

 private:
  void emit(SampleBlock&& b, std::vector<TrackedItem>& out);
  void drain(std::vector<TrackedItem>& out, std::vector<std::string>& log);
  void check_rate(const SampleBlock& b, std::vector<TrackedItem>& out, std::vector<std::string>& log);
  bool in_declared_gap(std::uint64_t first, std::uint64_t last) const;

  double nominal_rate_hz_;
  std::size_t axes_, window_;
  bool started_ = false, in_rate_mismatch_ = false;
  std::uint64_t expected_ = 0;                 // stream index of the next frame to record
  std::map<std::uint64_t, SampleBlock> held_;  // blocks ahead of expected_
  std::vector<std::pair<std::uint64_t, std::uint64_t>> declared_;  // recent gaps [first, end)
  IntegrityCounters c_;
};

}  // namespace pdrig::daq::stream
