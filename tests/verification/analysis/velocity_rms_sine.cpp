// Closed form: acceleration a(t) = A sin(2 pi f t) integrates to velocity of amplitude
// A/(2 pi f), so v_rms = A / (2 pi f) / sqrt(2). The PSD route divides each bin by
// (2 pi f_k)^2; Hann spreads a bin-centred tone over bins k-1, k, k+1 with power
// fractions 1/6, 2/3, 1/6, so the discrete result is
//   v = A/(sqrt(2) 2 pi) sqrt(2/3 / f^2 + 1/6 / (f - df)^2 + 1/6 / (f + df)^2),
// checked to 1e-6 (float samples); it differs from the closed form by ~ (df/f)^2 / 2
// relative, checked with tolerance (df/f)^2.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "daq/analysis/band_rms.hpp"
#include "daq/analysis/welch.hpp"
#include "signals.hpp"

using namespace pdrig::daq;

TEST(VelocityRms, sine_acceleration_gives_amplitude_over_omega_root_two) {
  const double fs = 25600, df = fs / 8192;
  for (double bin : {50.0, 320.0}) {  // 156.25 Hz and 1000 Hz
    const double f = bin * df, amp = 9.81;
    WelchOptions o;
    o.nperseg = 8192;
    o.noverlap = 4096;
    const auto x = test::tones({{amp, f, 0.4}}, fs, 8192 * 8);
    const BandRms v = velocity_rms(welch(x, 1, fs, o, "m/s^2"), 10, 5000);
    const double w = 2 * std::numbers::pi;
    const double discrete = amp / (std::sqrt(2.0) * w) *
                            std::sqrt(2.0 / 3 / (f * f) + 1.0 / 6 / ((f - df) * (f - df)) +
                                      1.0 / 6 / ((f + df) * (f + df)));
    const double closed = amp / (w * f) / std::sqrt(2.0);
    EXPECT_NEAR(v.rms[0], discrete, 1e-6 * discrete) << f;
    EXPECT_NEAR(v.rms[0], closed, (df / f) * (df / f) * closed) << f;
    EXPECT_EQ(v.unit, "m/s");
  }
}

TEST(VelocityRms, bin_width_error_converges_at_second_order) {
  // With e = df/f the discrete result above is the closed form times
  // sqrt(2/3 + 1/6 ((1 - e)^-2 + (1 + e)^-2)) = 1 + e^2/2 + O(e^4): halving df (doubling
  // nperseg) divides the error by 4, observed order 2 +- 0.02.
  const double fs = 25600, f = 156.25, amp = 1.0;  // on a bin for nperseg 4096, 8192, 16384
  const auto x = test::tones({{amp, f, 0.4}}, fs, 16384 * 8);
  const double closed = amp / (2 * std::numbers::pi * f) / std::sqrt(2.0);
  std::vector<double> err;
  for (std::size_t nperseg : {4096u, 8192u, 16384u}) {
    WelchOptions o;
    o.nperseg = nperseg;
    o.noverlap = nperseg / 2;
    const double v = velocity_rms(welch(x, 1, fs, o, "m/s^2"), 10, 5000).rms[0];
    const double eps = fs / nperseg / f;
    const double model =
        std::sqrt(2.0 / 3 + (1 / ((1 - eps) * (1 - eps)) + 1 / ((1 + eps) * (1 + eps))) / 6) - 1;
    EXPECT_NEAR(v / closed - 1, model, 1e-6) << nperseg;
    err.push_back(v / closed - 1);
  }
  EXPECT_NEAR(std::log2(err[0] / err[1]), 2.0, 0.02);
  EXPECT_NEAR(std::log2(err[1] / err[2]), 2.0, 0.02);
}
