#pragma once
// Band-limited RMS from a one-sided density PSD (spectrum.hpp):
//   rms^2 = integral_lo^hi P(f) df                       (same unit as the samples)
//   velocity rms^2 = integral_lo^hi P(f) / (2 pi f)^2 df  (acceleration -> velocity,
//   m/s^2 -> m/s; frequency-domain integration as in ISO 10816/20816 practice).
// P is taken constant across each bin: bin k covers [f_k - df/2, f_k + df/2]; the DC
// bin covers [0, df/2] and an even-length Nyquist bin [fs/2 - df/2, fs/2], each with
// density 2 P_k (the one-sided doubling scipy leaves out of those two bins). So the
// full range 0..fs/2 integrates to sum_k P_k df, which is the variance of the
// detrended signal (Parseval), and a bin cut by a band edge contributes the fraction
// of its width that lies inside the band. Velocity uses each bin's centre frequency
// for 1/(2 pi f)^2 and leaves out the DC bin (f = 0) entirely.

#include <string>
#include <string_view>
#include <vector>

#include "daq/analysis/spectrum.hpp"

namespace pdrig::daq {

struct BandRms {
  double lo_hz = 0;
  double hi_hz = 0;
  std::vector<double> rms;  ///< per axis
  std::string unit;         ///< e.g. "m/s^2" for band_rms, "m/s" for velocity_rms
  double vector_rms() const;  ///< sqrt(sum rms^2)
};

/// RMS in [lo_hz, hi_hz]. Throws std::invalid_argument unless the spectrum is
/// density-scaled and 0 <= lo_hz < hi_hz <= fs/2.
BandRms band_rms(const Spectrum& density, double lo_hz, double hi_hz);

/// RMS velocity in [lo_hz, hi_hz] from an acceleration density; same checks.
BandRms velocity_rms(const Spectrum& acceleration_density, double lo_hz, double hi_hz);

/// Unit of the time integral: "m/s^2" -> "m/s", "m/s" -> "m", otherwise "<unit>*s".
std::string integrated_unit(std::string_view unit);

}  // namespace pdrig::daq
