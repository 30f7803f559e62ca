#pragma once
// The DEM's OpenMP thread team: its size and this thread's rank (one place for the
// `_OPENMP` guards), the serial threshold, the static split of the list builds, and the
// barrier of the step loop. Threading: TeamBarrier is shared by the team of one parallel
// region; everything else is a pure function.
#include <atomic>
#include <cstddef>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pdrig::sim::dem {

/// Threads a parallel region started now would get (1 without OpenMP).
inline int max_team_size() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}
/// Size of the calling thread's team (1 outside a parallel region or without OpenMP).
inline int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}
/// Rank of the calling thread in its team (0 outside a parallel region).
inline int team_rank() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

/// Below this many particles the fork/join cost of a parallel region exceeds the work
/// (and on a loaded machine idle threads wait long), so small systems run serially.
inline constexpr std::ptrdiff_t kParallelMin = 1024;

/// Thread `rank`'s share [begin, end) of n items split into `team` equal ranges.
struct Range {
  std::ptrdiff_t begin, end;
};
inline Range static_range(std::ptrdiff_t n, int rank, int team) { return {n * rank / team, n * (rank + 1) / team}; }

/// Barrier of the step loop's threads: spins briefly (a barrier on a quiet machine ends
/// within microseconds), then sleeps on the futex, so that on a loaded machine a waiting
/// thread gives its core to the one it waits for instead of spinning for milliseconds
/// (libgomp's own barriers spin about 300k rounds before sleeping).
class TeamBarrier {
 public:
  void wait(int team) {
    if (team <= 1) return;
    const unsigned gen = gen_.load(std::memory_order_acquire);
    if (count_.fetch_add(1, std::memory_order_acq_rel) + 1 == team) {
      count_.store(0, std::memory_order_relaxed);
      gen_.store(gen + 1, std::memory_order_release);
      gen_.notify_all();
      return;
    }
    for (int k = 0; k < kSpin; ++k) {
      if (gen_.load(std::memory_order_acquire) != gen) return;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
    while (gen_.load(std::memory_order_acquire) == gen) gen_.wait(gen, std::memory_order_acquire);
  }

 private:
  static constexpr int kSpin = 2000;  // tens of microseconds
  alignas(64) std::atomic<int> count_{0};
  alignas(64) std::atomic<unsigned> gen_{0};
};

}  // namespace pdrig::sim::dem
