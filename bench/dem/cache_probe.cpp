// cache_probe: the memory hierarchy of the machine dem_bench runs on, for reading its
// figures (bench/dem/README.md, "What limits the full damper"): for working sets from 256 KB
// to 256 MB, one core's streaming read rate (eight independent sums over the array) and
// the latency of a dependent load (a pointer chase over a random cyclic permutation of the
// array's 64-byte lines, so neither the prefetchers nor out-of-order execution hide it).
// The size where the latency jumps is the last-level cache a working set must fit in; a
// machine without hardware counters (a virtual machine) shows it this way. Units: KiB,
// GB/s (1e9 bytes), ns. Run on a quiet core (`uptime`): other jobs share the caches.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <random>
#include <vector>

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Streams the array until about `total_bytes` have been read; returns GB/s.
double read_rate(const std::vector<double>& a, double total_bytes, double& sink) {
  const std::size_t n = a.size();
  const std::size_t reps = std::max<std::size_t>(1, static_cast<std::size_t>(total_bytes / (8.0 * n)));
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t r = 0; r < reps; ++r) {
    // Eight independent sums in registers: the loads, not the chain of adds, set the pace.
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0, s6 = 0, s7 = 0;
    const double* p = a.data();
    for (std::size_t i = 0; i + 8 <= n; i += 8) {
      s0 += p[i]; s1 += p[i + 1]; s2 += p[i + 2]; s3 += p[i + 3];
      s4 += p[i + 4]; s5 += p[i + 5]; s6 += p[i + 6]; s7 += p[i + 7];
    }
    sink += s0 + s1 + s2 + s3 + s4 + s5 + s6 + s7;
  }
  return static_cast<double>(reps) * 8.0 * static_cast<double>(n) / seconds_since(t0) / 1e9;
}

// Mean time of one dependent load over a random cycle through every line of `bytes`; ns.
double chase_latency(std::size_t bytes, std::size_t loads, std::size_t& sink) {
  constexpr std::size_t kLine = 64 / sizeof(std::size_t);
  const std::size_t lines = bytes / 64;
  std::vector<std::size_t> order(lines);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::shuffle(order.begin(), order.end(), std::mt19937_64(12345));
  std::vector<std::size_t> next(lines * kLine, 0);
  for (std::size_t k = 0; k < lines; ++k) next[order[k] * kLine] = order[(k + 1) % lines] * kLine;
  std::size_t p = order[0] * kLine;
  for (std::size_t k = 0; k < lines; ++k) p = next[p];  // one lap to warm the caches
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < loads; ++k) p = next[p];
  sink += p;
  return seconds_since(t0) / static_cast<double>(loads) * 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf(
        "usage: cache_probe\n"
        "Prints, for working sets of 256 KiB to 256 MiB, one core's streaming read rate [GB/s]\n"
        "and the latency of a dependent random load [ns]: where the latency jumps is the size of\n"
        "the last-level cache. About 30 s; run on a quiet machine (uptime).\n");
    return 0;
  }
  if (argc > 1) {
    std::fprintf(stderr, "cache_probe: unknown argument '%s' (try --help)\n", argv[1]);
    return 2;
  }
  double fsink = 0;
  std::size_t isink = 0;
  std::printf("%12s %16s %18s\n", "set [KiB]", "read [GB/s]", "dep. load [ns]");
  for (std::size_t kib : {256, 512, 1024, 2048, 4096, 8192, 16384, 24576, 32768, 49152, 65536, 262144}) {
    const std::size_t bytes = kib * 1024;
    const std::vector<double> a(bytes / sizeof(double), 1.0);
    const double gbs = read_rate(a, 8e9, fsink);
    const double ns = chase_latency(bytes, 10'000'000, isink);
    std::printf("%12zu %16.1f %18.1f\n", kib, gbs, ns);
    std::fflush(stdout);
  }
  if (fsink == 0 && isink == 42) std::printf("\n");  // keeps the sums alive
  return 0;
}
