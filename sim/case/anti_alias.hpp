#pragma once
// Anti-alias decimation of simulated sensor series, as the measuring chain's ADC filters
// before it samples: the model is sampled at N times the output rate fs and each series is
// low-pass filtered and kept at every N-th sample. Filter: linear-phase FIR, a windowed
// sinc with a Kaiser window (Kaiser 1974; Oppenheim & Schafer, Discrete-Time Signal
// Processing, 3rd ed., section 7.6): passband to 0.4 fs, stopband from 0.5 fs (the output's
// Nyquist frequency) at >= 90 dB, passband ripple <= 2e-4 dB, cutoff 0.45 fs, unit gain at
// 0 Hz; designed for A = 96 dB: beta = 0.1102 (A - 8.7), order 2M >= (A - 8) / (2.285 dw),
// dw = 2 pi 0.1 / N (247 taps at N = 4). Centred (zero phase): output
// sample k is the filtered value at input sample kN + M, so the series needs M input
// samples before its first output instant and M after its last. Units: those of the series.
#include <cstddef>
#include <vector>

namespace pdrig::sim {

struct AntiAliasFilter {
  int factor = 1;              ///< N: input samples per output sample
  std::vector<double> taps;    ///< 2M + 1 coefficients, symmetric, summing to 1
  int half_length() const { return static_cast<int>(taps.size() / 2); }  ///< M
};

/// The filter for decimation by `factor` (2 to 64); throws std::invalid_argument otherwise.
AntiAliasFilter design_anti_alias(int factor);

/// Decimates `in` (interleaved, `components` values per sample, (n_out - 1) N + 2M + 1
/// samples at least) to n_out samples. Throws std::invalid_argument when it is shorter.
template <class T>
std::vector<T> decimate(const std::vector<T>& in, std::size_t components, std::size_t n_out,
                        const AntiAliasFilter& f);

}  // namespace pdrig::sim
