#pragma once
// One-sided power spectra as produced by Welch's method, and the peak-amplitude
// spectrum derived from them.
// Definitions follow scipy.signal.welch (return_onesided=True), per axis, bins
// f_k = k fs / nperseg, k = 0..nperseg/2:
//   density  [unit^2/Hz]: P_k = c_k |X_k|^2 / (fs S2)
//   spectrum [unit^2]   : P_k = c_k |X_k|^2 / S1^2
// X_k = DFT of the detrended, windowed segment, S1 = sum w, S2 = sum w^2,
// c_k = 1 at DC and (even nperseg) Nyquist, 2 elsewhere. ENBW = fs S2 / S1^2 [Hz],
// so spectrum = density * ENBW (Heinzel, Ruediger, Schilling 2002, eq. 21-24).

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "daq/analysis/detrend.hpp"
#include "daq/analysis/window.hpp"

namespace pdrig::daq {

enum class Scaling { density, spectrum };
enum class Average { mean, median };

/// "density" | "spectrum"; throws std::invalid_argument listing the valid names.
Scaling parse_scaling(std::string_view name);
std::string_view scaling_name(Scaling s);
/// "mean" | "median"; throws std::invalid_argument listing the valid names.
Average parse_average(std::string_view name);
std::string_view average_name(Average a);

/// Unit of a power spectrum of samples in `sample_unit`: "(m/s^2)^2/Hz" (density) or
/// "(m/s^2)^2" (spectrum); a plain unit is not bracketed: "V^2/Hz".
std::string power_unit(std::string_view sample_unit, Scaling scaling);

struct Spectrum {
  double sample_rate_hz = 0;
  std::vector<double> frequency_hz;           ///< nperseg/2 + 1 bins, as scipy.fft.rfftfreq
  std::vector<std::vector<double>> value;     ///< [axis][bin], one-sided, in `unit`
  Scaling scaling = Scaling::density;
  std::string unit;                           ///< e.g. "(m/s^2)^2/Hz"
  std::string sample_unit;                    ///< unit of the time samples, e.g. "m/s^2"
  std::size_t segments = 0;                   ///< segments averaged
  double enbw_hz = 0;                         ///< equivalent noise bandwidth fs S2 / S1^2
  WindowKind window = WindowKind::hann;
  std::size_t nperseg = 0;
  std::size_t noverlap = 0;
  Detrend detrend = Detrend::constant;
  Average average = Average::mean;

  double bin_width_hz() const { return sample_rate_hz / static_cast<double>(nperseg); }
  std::size_t axes() const { return value.size(); }
};

/// Peak amplitude per bin, in the sample unit.
struct AmplitudeSpectrum {
  std::vector<double> frequency_hz;
  std::vector<std::vector<double>> amplitude;  ///< [axis][bin]
  std::string unit;                            ///< the sample unit
  WindowKind window = WindowKind::hann;
  double bin_width_hz = 0;
};

/// Peak amplitude A_k = sqrt(2 P_k) from a spectrum-scaled P (sqrt(P_k) at DC and at
/// an even-length Nyquist bin, which are not doubled). The 1/S1^2 scaling already
/// divides out the window's coherent gain, so a sine of amplitude A centred on a bin
/// reads A there; off-centre it reads A * window_gain(window, offset) (flat-top:
/// >= 0.99887 A anywhere, Hann >= 0.849 A). A density-scaled input is first
/// converted with P_spectrum = P_density * enbw_hz (exact). Tones read from a
/// median-averaged spectrum come out 1/sqrt(median bias) high (up to 1/sqrt(ln 2),
/// +20 %) because scipy's bias correction assumes noise: use Average::mean for tones.
AmplitudeSpectrum amplitude_spectrum(const Spectrum& spectrum);

}  // namespace pdrig::daq
