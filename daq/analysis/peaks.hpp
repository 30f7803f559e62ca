#pragma once
// Spectral peak picking: local maxima of a sampled spectrum (PSD, power or amplitude
// spectrum), strongest first, refined by fitting a parabola through the natural log
// of the three values around each maximum (Gaussian interpolation; Smith & Serra
// 1987, PARSHL; Gasior & Gonzalez 2004, CERN-AB-2004-023):
//   d = (ln v[k-1] - ln v[k+1]) / (2 (ln v[k-1] - 2 ln v[k] + ln v[k+1])),  |d| <= 1/2
//   f = f_k + d df,   v = exp(ln v[k] - (ln v[k-1] - ln v[k+1]) d / 4).
// Why the log: the main lobes of the usual windows are close to Gaussians, whose log
// is exactly a parabola, and log P = 2 log |X| + const, so the refined frequency is
// the same whether a power or an amplitude spectrum is passed in (a parabola on the
// linear values is not). Frequency error for a lone sine (Welch, spectrum scaling):
// Hann <= 0.016 bin, Hamming <= 0.016, Blackman <= 0.007, flat-top <= 0.14,
// rectangular <= 0.17; the refined value of a Hann peak is high by at most 3.8 % in
// amplitude (use bin_value with a flat-top window for amplitudes).

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace pdrig::daq {

struct Peak {
  std::size_t bin = 0;          ///< index of the local maximum
  double frequency_hz = 0;      ///< interpolated
  double value = 0;             ///< interpolated, in the unit of the input values
  double bin_frequency_hz = 0;  ///< frequency_hz[bin]
  double bin_value = 0;         ///< values[bin]
};

/// Optional limits of the search.
struct PeakLimits {
  double lo_hz = 0;  ///< only maxima with lo_hz <= frequency_hz[bin] <= hi_hz
  double hi_hz = std::numeric_limits<double>::infinity();
  double min_value = 0;  ///< only maxima with values[bin] > min_value
};

/// Up to max_count local maxima (v[k-1] < v[k] >= ... > v[r+1] for a plateau k..r,
/// which is reported at its middle bin and not interpolated), strongest (by the
/// interpolated value) first, each
/// at least min_separation_hz from every stronger peak kept. The first and last
/// bins are never peaks (DC, Nyquist: no neighbour on one side). Values <= 0 around a
/// maximum disable the interpolation there (the bin is reported as is).
/// frequency_hz must be increasing and as long as values (std::invalid_argument).
std::vector<Peak> find_peaks(std::span<const double> frequency_hz, std::span<const double> values,
                             std::size_t max_count, double min_separation_hz,
                             const PeakLimits& limits = {});

}  // namespace pdrig::daq
