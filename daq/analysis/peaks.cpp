#include "daq/analysis/peaks.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pdrig::daq {

std::vector<Peak> find_peaks(std::span<const double> frequency_hz, std::span<const double> values,
                             std::size_t max_count, double min_separation_hz,
                             const PeakLimits& limits) {
  const std::size_t n = values.size();
  if (frequency_hz.size() != n)
    throw std::invalid_argument("find_peaks: " + std::to_string(frequency_hz.size()) +
                                " frequencies for " + std::to_string(n) +
                                " values: must be the same length");
  for (std::size_t k = 1; k < n; ++k)
    if (!(frequency_hz[k] > frequency_hz[k - 1]))
      throw std::invalid_argument("find_peaks: frequency_hz[" + std::to_string(k) +
                                  "] = " + std::to_string(frequency_hz[k]) +
                                  ": must be increasing");
  if (!(min_separation_hz >= 0))
    throw std::invalid_argument("find_peaks: min_separation_hz = " +
                                std::to_string(min_separation_hz) + ": must be >= 0");

  std::vector<Peak> candidates;
  for (std::size_t k = 1; k + 1 < n;) {
    if (!(values[k] > values[k - 1])) {
      ++k;
      continue;
    }
    std::size_t r = k;  // plateau k..r of equal values
    while (r + 1 < n && values[r + 1] == values[k]) ++r;
    if (r + 1 >= n || !(values[r + 1] < values[r])) {
      k = r + 1;
      continue;
    }
    Peak p;
    p.bin = (k + r) / 2;
    p.bin_frequency_hz = frequency_hz[p.bin];
    p.bin_value = values[p.bin];
    p.frequency_hz = p.bin_frequency_hz;
    p.value = p.bin_value;
    if (r == k && values[k - 1] > 0 && values[k] > 0 && values[k + 1] > 0) {
      const double a = std::log(values[k - 1]);
      const double b = std::log(values[k]);
      const double c = std::log(values[k + 1]);
      const double den = a - 2 * b + c;  // < 0 at a strict maximum
      if (den < 0) {
        const double d = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
        const double step = d >= 0 ? frequency_hz[k + 1] - frequency_hz[k]
                                   : frequency_hz[k] - frequency_hz[k - 1];
        p.frequency_hz = frequency_hz[k] + d * step;
        p.value = std::exp(b - 0.25 * (a - c) * d);
      }
    }
    const bool in_range = p.bin_frequency_hz >= limits.lo_hz &&
                          p.bin_frequency_hz <= limits.hi_hz && p.bin_value > limits.min_value;
    if (in_range) candidates.push_back(p);
    k = r + 1;
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Peak& x, const Peak& y) { return x.value > y.value; });
  std::vector<Peak> kept;
  for (const Peak& p : candidates) {
    if (kept.size() >= max_count) break;
    bool far = true;
    for (const Peak& q : kept)
      if (std::abs(p.frequency_hz - q.frequency_hz) < min_separation_hz) far = false;
    if (far) kept.push_back(p);
  }
  return kept;
}

}  // namespace pdrig::daq
