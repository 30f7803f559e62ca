#include "sim/dem/block_partition.hpp"

#include <algorithm>
#include <chrono>

#if defined(__x86_64__)
#include <x86intrin.h>
#endif

namespace pdrig::sim::dem {

std::uint64_t BlockPartition::ticks() {
#if defined(__x86_64__)
  return __rdtsc();
#else
  return static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
}

void BlockPartition::rebalance(std::ptrdiff_t blocks, int team) {
  team = std::max(team, 1);
  const bool measured = static_cast<std::ptrdiff_t>(time_.size()) == blocks &&
                        std::any_of(time_.begin(), time_.end(), [](std::uint64_t t) { return t > 0; });
  split_.assign(team + 1, blocks);
  split_[0] = 0;
  if (!measured) {
    for (int t = 1; t < team; ++t) split_[t] = blocks * t / team;
  } else {
    // Boundary t at the block edge nearest to t/team of the total time.
    double total = 0;
    for (std::uint64_t x : time_) total += static_cast<double>(x);
    double sum = 0;
    std::ptrdiff_t b = 0;
    for (int t = 1; t < team; ++t) {
      const double target = total * t / team;
      while (b < blocks && sum + static_cast<double>(time_[b]) <= target) sum += static_cast<double>(time_[b++]);
      // Take block b too when that ends closer to the target.
      if (b < blocks && sum + static_cast<double>(time_[b]) - target < target - sum) sum += static_cast<double>(time_[b++]);
      split_[t] = std::max(b, split_[t - 1]);
    }
  }
  time_.assign(blocks, 0);
}

}  // namespace pdrig::sim::dem
