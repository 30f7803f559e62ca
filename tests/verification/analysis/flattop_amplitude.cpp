// Closed form: a sine of amplitude A, d bins from the nearest bin centre, reads
// A G(d) in the flat-top amplitude spectrum, where G is the window's DTFT
//   G(d) = [a0 sinc d + sum_k a_k/2 (sinc(d-k) + sinc(d+k))] / a0
// with scipy's flattop coefficients (exact as nperseg -> inf; for 8192 the Dirichlet
// kernel differs from sinc by O((d/n)^2) ~ 1e-8, and the negative-frequency image,
// 2000 bins away, adds < 1e-6 A). Tolerance against A G(d): 1e-5 A.
// Requirement checked: |reading/A - 1| <= 0.1 % for |d| <= 0.45. At exactly half a bin
// the scipy/MATLAB 5-term flat-top reads 0.113 % low (G(0.5) = 0.998875, its specified
// passband ripple of < 0.01 dB); that is checked as well, bound 0.115 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "daq/analysis/welch.hpp"
#include "signals.hpp"

using namespace pdrig::daq;

namespace {

double sinc(double x) { return x == 0 ? 1.0 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x); }

double flattop_gain(double d) {
  const double a[] = {0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368};
  double g = a[0] * sinc(d);
  for (int k = 1; k < 5; ++k) g += 0.5 * a[k] * (sinc(d - k) + sinc(d + k));
  return std::abs(g) / a[0];
}

}  // namespace

TEST(FlattopAmplitude, reads_the_amplitude_within_a_tenth_of_a_percent_between_bins) {
  const double fs = 25600, df = fs / 8192, amp = 2.0;
  WelchOptions o;
  o.window = WindowKind::flattop;
  o.nperseg = 8192;
  o.noverlap = 4096;
  o.scaling = Scaling::spectrum;
  for (double d : {0.0, 0.1, 0.2, 0.25, 0.3, 0.4, 0.45, -0.3, 0.5}) {
    const double f = (1000 + d) * df;
    const auto x = test::tones({{amp, f, 0.7}}, fs, 8192 * 6);
    const AmplitudeSpectrum s = amplitude_spectrum(welch(x, 1, fs, o, "m/s^2"));
    // Bin 1000 is the nearest to the tone (for d = 0.5 bins 1000 and 1001 tie).
    const double reading = s.amplitude[0][1000];
    const double best = *std::max_element(s.amplitude[0].begin() + 990, s.amplitude[0].begin() + 1010);
    EXPECT_NEAR(reading, best, 1e-6 * amp) << "d = " << d;
    EXPECT_NEAR(reading, amp * flattop_gain(d), 1e-5 * amp) << "d = " << d;
    if (std::abs(d) <= 0.45)
      EXPECT_LE(std::abs(reading / amp - 1), 1e-3) << "d = " << d;
    else
      EXPECT_LE(std::abs(reading / amp - 1), 1.15e-3) << "d = " << d;
  }
  EXPECT_NEAR(flattop_gain(0.5), 0.998875, 1e-6);
}
