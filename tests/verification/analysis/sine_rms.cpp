// Closed form: x(t) = A sin(2 pi f t + phi) has RMS A / sqrt(2) over whole periods.
// Checked three ways: time-domain ChannelStats, the integral of the Welch density
// (Parseval: sum_k P_k df is the window-weighted mean square, which for Hann equals
// A^2/2 exactly when f sits on a bin >= 2 bins from DC, since w^2 has DFT support of
// +-2 bins and x^2 - A^2/2 lives at 2f), and the flat-top amplitude spectrum (reads A
// at a bin-centred tone). Tolerance 1e-6: the samples are float32 (2^-24 relative
// rounding, ~6e-8 A in the RMS); everything else is double round-off.
#include <gtest/gtest.h>

#include <cmath>

#include "daq/analysis/band_rms.hpp"
#include "daq/analysis/channel_stats.hpp"
#include "daq/analysis/welch.hpp"
#include "signals.hpp"

using namespace pdrig::daq;

namespace {
constexpr double fs = 25600, a = 3.7, f = 250.0;  // bin 80 of nperseg 8192
}

TEST(SineRms, time_domain_rms_is_amplitude_over_root_two) {
  const auto x = test::tones({{a, f, 0.3}}, fs, 25600 * 2);  // 500 periods
  for (Detrend d : {Detrend::none, Detrend::constant, Detrend::linear}) {
    ChannelStats st(1, d, fs);
    st.push(x);
    EXPECT_NEAR(st.rms(0), a / std::sqrt(2.0), 1e-6 * a) << detrend_name(d);
  }
}

TEST(SineRms, integral_of_welch_density_is_amplitude_over_root_two) {
  const auto x = test::tones({{a, f, 0.3}}, fs, 25600 * 4);
  WelchOptions o;
  o.nperseg = 8192;
  o.noverlap = 4096;
  const Spectrum p = welch(x, 1, fs, o, "m/s^2");
  EXPECT_NEAR(band_rms(p, 0, fs / 2).rms[0], a / std::sqrt(2.0), 1e-6 * a);
}

TEST(SineRms, flat_top_amplitude_spectrum_reads_the_amplitude) {
  const auto x = test::tones({{a, f, 0.3}}, fs, 25600 * 4);
  WelchOptions o;
  o.window = WindowKind::flattop;
  o.nperseg = 8192;
  o.noverlap = 4096;
  o.scaling = Scaling::spectrum;
  const AmplitudeSpectrum s = amplitude_spectrum(welch(x, 1, fs, o, "m/s^2"));
  EXPECT_NEAR(s.amplitude[0][80], a, 1e-6 * a);
}
