// Integrity tracking: every irregularity becomes a counter and a gap marker, and the
// recorded sequence (blocks + gap lost_samples) accounts for every stream index.
#include <gtest/gtest.h>

#include "daq/stream/integrity.hpp"

using namespace pdrig::daq::stream;

namespace {

SampleBlock block(std::uint64_t first, std::size_t frames, double rate = 100) {
  SampleBlock b;
  b.first_sample_index = first;
  b.sample_rate_hz = rate;
  for (std::size_t k = 0; k < frames; ++k) b.samples.push_back(static_cast<float>(first + k));
  return b;
}

/// "B<first>:<n>" for blocks, "G<reason>:<lost>" for gaps.
std::string describe(const std::vector<TrackedItem>& items) {
  std::string s;
  for (const auto& it : items) {
    // append() rather than a chain of operator+: the chain trips GCC 12's -Wrestrict false
    // positive.
    if (it.is_gap)
      s.append("G").append(it.reason).append(":").append(std::to_string(it.lost_samples)).append(" ");
    else
      s.append("B")
          .append(std::to_string(it.block.first_sample_index))
          .append(":")
          .append(std::to_string(it.block.samples.size()))
          .append(" ");
  }
  return s;
}

}  // namespace

TEST(Integrity, contiguous_blocks_pass_unchanged) {
  IntegrityTracker t(100, 1, 0);
  std::vector<TrackedItem> out;
  std::vector<std::string> log;
  t.push(block(50, 10), out, log);
  t.push(block(60, 5), out, log);
  EXPECT_EQ(describe(out), "B50:10 B60:5 ");
  EXPECT_TRUE(log.empty());
  EXPECT_EQ(t.counters().samples, 15u);
}

TEST(Integrity, sequence_gap_is_marked_with_the_lost_count) {
  IntegrityTracker t(100, 1, 0);
  std::vector<TrackedItem> out;
  std::vector<std::string> log;
  t.push(block(0, 10), out, log);
  t.push(block(25, 10), out, log);
  EXPECT_EQ(describe(out), "B0:10 Gsequence_gap:15 B25:10 ");
  EXPECT_EQ(t.counters().sequence_gaps, 1u);
  EXPECT_EQ(t.counters().lost_samples, 15u);
  EXPECT_EQ(log.size(), 1u);
  // The late block arrives after its gap was recorded: dropped, counted, no new marker.
  out.clear();
  t.push(block(10, 15), out, log);
  EXPECT_EQ(describe(out), "");
  EXPECT_EQ(t.counters().late_dropped_samples, 15u);
}

TEST(Integrity, duplicates_are_dropped_and_partial_overlap_trimmed) {
  IntegrityTracker t(100, 1, 0);
  std::vector<TrackedItem> out;
  std::vector<std::string> log;
  t.push(block(0, 10), out, log);
  t.push(block(0, 10), out, log);
  t.push(block(5, 10), out, log);
  EXPECT_EQ(describe(out), "B0:10 Gduplicate:0 Gduplicate:0 B10:5 ");
  EXPECT_EQ(t.counters().duplicate_samples, 15u);
}

TEST(Integrity, reordering_inside_the_window_is_repaired_and_marked) {
  IntegrityTracker t(100, 1, 4);
  std::vector<TrackedItem> out;
  std::vector<std::string> log;
  t.push(block(0, 10), out, log);
  t.push(block(20, 10), out, log);
  t.push(block(30, 10), out, log);
  EXPECT_EQ(t.held_blocks(), 2u);
  t.push(block(10, 10), out, log);
  EXPECT_EQ(describe(out), "B0:10 Greordered:0 B10:10 B20:10 B30:10 ");
  EXPECT_EQ(t.counters().reordered, 1u);
  EXPECT_EQ(t.counters().lost_samples, 0u);
}

TEST(Integrity, a_full_window_declares_the_gap) {
  IntegrityTracker t(100, 1, 2);
  std::vector<TrackedItem> out;
  std::vector<std::string> log;
  t.push(block(0, 10), out, log);
  for (std::uint64_t f = 20; f <= 40; f += 10) t.push(block(f, 10), out, log);
  EXPECT_EQ(describe(out), "B0:10 Gsequence_gap:10 B20:10 B30:10 B40:10 ");
}

TEST(Integrity, release_flushes_held_blocks_at_the_end) {
  IntegrityTracker t(100, 1, 8);
  std::vector<TrackedItem> out;
  std::vector<std::string> log;
  t.push(block(0, 10), out, log);
  t.push(block(15, 5), out, log);
  t.release(out, log);
  EXPECT_EQ(describe(out), "B0:10 Gsequence_gap:5 B15:5 ");
}

TEST(Integrity, rate_mismatch_is_marked_once_per_episode) {
  IntegrityTracker t(100, 1, 0);
  std::vector<TrackedItem> out;
  std::vector<std::string> log;
  t.push(block(0, 10, 100), out, log);
  t.push(block(10, 10, 101), out, log);
  t.push(block(20, 10, 101), out, log);
  t.push(block(30, 10, 100), out, log);
  t.push(block(40, 10, 99), out, log);
  EXPECT_EQ(describe(out), "B0:10 Grate_mismatch:0 B10:10 B20:10 B30:10 Grate_mismatch:0 B40:10 ");
  EXPECT_EQ(t.counters().rate_mismatches, 2u);
}

TEST(Integrity, every_stream_index_is_accounted_for_under_random_faults) {
  // Oracle: the recorded frames plus the lost counts must cover [0, end) exactly once,
  // in order, whatever mix of drops, duplicates and swaps the stream suffers.
  std::uint64_t seed = 12345;
  auto rnd = [&] { return (seed = seed * 6364136223846793005ull + 1442695040888963407ull) >> 33; };
  IntegrityTracker t(100, 1, 3);
  std::vector<SampleBlock> sent;
  for (std::uint64_t f = 0; f < 2000; f += 8) sent.push_back(block(f, 8));
  std::vector<SampleBlock> wire;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    auto r = rnd() % 10;
    if (r == 0) continue;                                         // lost
    wire.push_back(sent[i]);
    if (r == 1) wire.push_back(sent[i]);                          // duplicated
    if (r == 2 && wire.size() >= 2) std::swap(wire[wire.size() - 1], wire[wire.size() - 2]);
  }
  std::vector<TrackedItem> out;
  std::vector<std::string> log;
  for (auto& b : wire) t.push(b, out, log);
  t.release(out, log);
  std::uint64_t next = wire.front().first_sample_index;
  for (const auto& it : out) {
    if (it.is_gap) {
      next += static_cast<std::uint64_t>(it.lost_samples);
      continue;
    }
    ASSERT_EQ(it.block.first_sample_index, next);
    for (std::size_t k = 0; k < it.block.samples.size(); ++k)
      ASSERT_EQ(it.block.samples[k], static_cast<float>(next + k));
    next += it.block.samples.size();
  }
  EXPECT_EQ(next, t.expected_index());
  EXPECT_GT(t.counters().duplicates, 0u);
  EXPECT_GT(t.counters().reordered + t.counters().sequence_gaps, 0u);
}
