#pragma once
// Spectral windows, periodic ("DFT-even") form for Welch segments of n samples:
//   w[j] = sum_k a_k cos(k (2 pi j / n - pi)),  j = 0..n-1,
// evaluated exactly as scipy.signal.get_window(name, n) (fftbins=True, scipy 1.10)
// does: same coefficients, same linspace, same order of additions. With numpy's cos
// taken from the C library the values are bit-identical to scipy's; numpy's AVX-512
// (SVML) cos, used on AVX-512 machines, differs by up to 1 ulp (<= 4.5e-16).
// Coefficients (Harris 1978, Proc. IEEE 66(1); flat-top: the 5-term window of
// scipy.signal.windows.flattop / MATLAB flattopwin, see Heinzel, Ruediger, Schilling
// 2002, "Spectrum and spectral density estimation by the DFT"):
//   rectangular 1;  hann 0.5, 0.5;  hamming 0.54, 0.46;  blackman 0.42, 0.5, 0.08;
//   flattop 0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368.
// Dimensionless. n = 0 gives an empty window, n = 1 gives {1} (as scipy).

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

namespace pdrig::daq {

enum class WindowKind { rectangular, hann, hamming, blackman, flattop };

/// "rectangular" | "hann" | "hamming" | "blackman" | "flattop". Throws
/// std::invalid_argument naming the bad name and listing the valid ones.
WindowKind parse_window(std::string_view name);
std::string_view window_name(WindowKind kind);

/// The cosine-sum coefficients a_k of `kind` (signs as in the formula above).
std::span<const double> window_coefficients(WindowKind kind);

/// Periodic window of n samples, identical to scipy.signal.get_window(name, n).
std::vector<double> make_window(WindowKind kind, std::size_t n);

/// Sums that set the scale of a windowed spectrum (Heinzel et al. 2002, sec. 8-11).
struct WindowSums {
  std::size_t n = 0;
  double sum = 0;          ///< S1 = sum w
  double sum_squares = 0;  ///< S2 = sum w^2
  /// Coherent gain S1/n: amplitude of a bin-centred sine is scaled by this.
  double coherent_gain() const { return sum / static_cast<double>(n); }
  /// Equivalent noise bandwidth in bins, n S2 / S1^2 (1.5 for Hann).
  double enbw_bins() const { return static_cast<double>(n) * sum_squares / (sum * sum); }
  /// Equivalent noise bandwidth in Hz, fs S2 / S1^2.
  double enbw_hz(double sample_rate_hz) const { return sample_rate_hz * sum_squares / (sum * sum); }
};
WindowSums window_sums(std::span<const double> w);

/// Amplitude response of the window at a tone `offset_bins` away from a bin centre,
/// relative to the bin-centred response: |W(d)| / |W(0)| for n -> infinity, where the
/// DTFT of the (centred) cosine sum is
///   W(d)/n = a_0 sinc(d) + sum_{k>=1} a_k/2 [sinc(d - k) + sinc(d + k)],  sinc x = sin(pi x)/(pi x).
/// Gain at d = 0.5 (worst scalloping): rectangular 0.637, hann 0.849, flattop 0.99887
/// (-0.0098 dB, i.e. scipy's flat-top reads up to 0.113 % low half-way between bins).
double window_gain(WindowKind kind, double offset_bins);

}  // namespace pdrig::daq
