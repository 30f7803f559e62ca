#pragma once
// Static, cost-balanced split of the force loop's particle blocks among the threads.
//
// Why static: each thread keeps the same blocks in both passes and from step to step, so a
// block's particles, pairs and partner shares stay in the caches of the core that works on
// them. With blocks handed out dynamically, every pass moved about half of them to the
// other core: on the 2-core test machines 2 threads then gave 1.3-1.4x the 1-thread rate,
// with the split below 2.3x on the full damper (each core's working set halves).
// Why measured cost: blocks differ (dense bed or free flight, walls or none), so equal
// block counts left one thread waiting for the other. The passes time every block they run
// (no race: one thread per block) and rebalance() moves the boundaries to equal measured
// time; a thread that lost its core to another job looks slower and gets less next time.
// One split serves both passes of a step: two splits balanced each pass separately but
// moved the blocks between them to the other core twice a step, for no net gain (measured).
// Which thread runs a block does not change any result (the sums stay per block).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pdrig::sim::dem {

class BlockPartition {
 public:
  /// Splits `blocks` blocks among `team` threads: equal measured time since the last call
  /// when that was measured for the same blocks, equal counts otherwise. Clears the times.
  void rebalance(std::ptrdiff_t blocks, int team);
  std::ptrdiff_t begin(int thread) const { return split_[thread]; }
  std::ptrdiff_t end(int thread) const { return split_[thread + 1]; }
  /// Adds a block's time (ticks) of one pass; each block is timed by one thread.
  void add_time(std::ptrdiff_t block, std::uint64_t ticks) { time_[block] += ticks; }

  /// A cheap monotonic tick count (the time stamp counter on x86-64).
  static std::uint64_t ticks();

 private:
  std::vector<std::uint64_t> time_;
  std::vector<std::ptrdiff_t> split_{0, 0};
};

/// Adds the time from its construction to its end to one block of a partition.
class BlockTimer {
 public:
  BlockTimer(BlockPartition& p, std::ptrdiff_t block) : p_(p), block_(block), t0_(BlockPartition::ticks()) {}
  ~BlockTimer() { p_.add_time(block_, BlockPartition::ticks() - t0_); }
  BlockTimer(const BlockTimer&) = delete;
  BlockTimer& operator=(const BlockTimer&) = delete;

 private:
  BlockPartition& p_;
  std::ptrdiff_t block_;
  std::uint64_t t0_;
};

}  // namespace pdrig::sim::dem
