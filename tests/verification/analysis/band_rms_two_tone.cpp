// Closed form: for x = A1 sin(2 pi f1 t) + A2 sin(2 pi f2 t), the band RMS over a band
// holding only f1 is A1/sqrt(2). With Hann and both tones on bin centres (and whole
// periods per segment, so the segment mean is zero) each tone's power lies in its bin
// and the two neighbours only, so a band covering them is exact to float32 rounding
// (tolerance 1e-6); a band between the tones holds nothing (< 1e-6 A). Off-centre
// tones leak through Hann's sidelobes (-31 dB, falling 18 dB/octave): a band of +-16
// bins keeps > 99.99 % of the power, tolerance 1e-4.
#include <gtest/gtest.h>

#include <cmath>

#include "daq/analysis/band_rms.hpp"
#include "daq/analysis/welch.hpp"
#include "signals.hpp"

using namespace pdrig::daq;

namespace {
constexpr double fs = 25600, df = 25600.0 / 8192;

Spectrum psd(const std::vector<float>& x) {
  WelchOptions o;
  o.nperseg = 8192;
  o.noverlap = 4096;
  return welch(x, 1, fs, o, "m/s^2");
}
}  // namespace

TEST(BandRmsTwoTone, band_around_one_tone_picks_only_that_tone) {
  const double a1 = 1.0, f1 = 80 * df, a2 = 0.3, f2 = 640 * df;  // 250 Hz, 2000 Hz
  const Spectrum p = psd(test::tones({{a1, f1, 0.2}, {a2, f2, 1.1}}, fs, 8192 * 8));
  EXPECT_NEAR(band_rms(p, 200, 300).rms[0], a1 / std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(band_rms(p, 1900, 2100).rms[0], a2 / std::sqrt(2.0), 1e-6);
  EXPECT_LT(band_rms(p, 500, 1500).rms[0], 1e-6);
  const double both = std::sqrt((a1 * a1 + a2 * a2) / 2);
  EXPECT_NEAR(band_rms(p, 0, fs / 2).rms[0], both, 1e-6);
}

TEST(BandRmsTwoTone, off_centre_tones_stay_within_a_wider_band) {
  const double a1 = 1.0, f1 = 80.37 * df, a2 = 0.3, f2 = 640.81 * df;
  const Spectrum p = psd(test::tones({{a1, f1, 0.2}, {a2, f2, 1.1}}, fs, 8192 * 8));
  EXPECT_NEAR(band_rms(p, f1 - 16 * df, f1 + 16 * df).rms[0], a1 / std::sqrt(2.0), 1e-4 * a1);
  EXPECT_NEAR(band_rms(p, f2 - 16 * df, f2 + 16 * df).rms[0], a2 / std::sqrt(2.0), 1e-4 * a1);
}
