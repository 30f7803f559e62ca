#pragma once
// Counter-based Gaussian numbers for the bench emulator: value i of a stream is a pure
// function of (seed, stream, i), so a source can be read in blocks of any size, or two
// sources can be interleaved, and frame k is always the same. Bits come from the
// SplitMix64 output function (Steele, Lea & Flood, "Fast splittable pseudorandom number
// generators", OOPSLA 2014) applied to base + (i + 1) * golden gamma; normals from the
// Box-Muller transform. Written out here, rather than std::normal_distribution, because
// the standard leaves that algorithm to each library: this gives the same numbers with
// libstdc++ and libc++ (up to the last bits of log/sin/cos in the C library).

#include <cmath>
#include <cstdint>
#include <utility>

namespace pdrig::daq {

/// SplitMix64 finaliser: a bijective 64-bit mix.
constexpr std::uint64_t splitmix64_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Independent N(0, 1) pairs indexed by a counter. Immutable and cheap to copy.
class CounterNormal {
 public:
  CounterNormal(std::uint64_t seed, std::uint64_t stream)
      : base_(splitmix64_mix(splitmix64_mix(seed + golden_gamma) +
                             (stream + 1) * 0xD1B54A32D192ED03ULL)) {}

  /// 64 random bits number i of this stream.
  std::uint64_t bits(std::uint64_t i) const { return splitmix64_mix(base_ + (i + 1) * golden_gamma); }

  /// Two independent standard normals, pair number i (uses bits 2i and 2i + 1).
  std::pair<double, double> pair(std::uint64_t i) const {
    constexpr double two_pow_minus_53 = 1.0 / 9007199254740992.0;
    const double u1 = static_cast<double>((bits(2 * i) >> 11) + 1) * two_pow_minus_53;  // (0, 1]
    const double u2 = static_cast<double>(bits(2 * i + 1) >> 11) * two_pow_minus_53;    // [0, 1)
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * 3.14159265358979323846 * u2;
    return {r * std::cos(a), r * std::sin(a)};
  }

 private:
  static constexpr std::uint64_t golden_gamma = 0x9E3779B97F4A7C15ULL;
  std::uint64_t base_;
};

}  // namespace pdrig::daq
