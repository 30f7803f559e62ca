// Error bound of the log-parabolic peak frequency: for a sine d bins from a bin
// centre, Hann's kernel is |W(d)| ~ |sinc(d) / (1 - d^2)| (n -> inf), so fitting a
// parabola to ln P at bins -1, 0, +1 predicts the estimate
//   d_hat = (L(-1-d) - L(1-d)) / (2 (L(-1-d) - 2 L(-d) + L(1-d))),  L = 2 ln |W|,
// whose worst error over d in [0, 1) is 0.016 bin (0.007 for Blackman). Checked: the
// measured estimate matches this prediction to 1e-3 bin (finite n, float samples) and
// stays within 0.02 bin (Hann) / 0.01 bin (Blackman) of the true frequency.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "daq/analysis/peaks.hpp"
#include "daq/analysis/welch.hpp"
#include "signals.hpp"

using namespace pdrig::daq;

namespace {

double sinc(double x) { return x == 0 ? 1.0 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x); }

double kernel(WindowKind k, double d) {
  if (k == WindowKind::hann) return std::abs(sinc(d) / (1 - d * d));
  // Blackman a = 0.42, 0.5, 0.08 (centred form): a0 sinc d + a_k/2 (sinc(d-k) + sinc(d+k)).
  return std::abs(0.42 * sinc(d) + 0.25 * (sinc(d - 1) + sinc(d + 1)) +
                  0.04 * (sinc(d - 2) + sinc(d + 2)));
}

// Estimator prediction for a tone at bin offset d in [0, 1), nearest bin chosen.
double predicted_offset(WindowKind k, double d) {
  const double c = d <= 0.5 ? 0.0 : 1.0;  // peak bin
  auto L = [&](double bin) { return 2 * std::log(kernel(k, bin - d)); };
  const double a = L(c - 1), b = L(c), e = L(c + 1);
  return c + 0.5 * (a - e) / (a - 2 * b + e);
}

}  // namespace

TEST(PeakInterpolation, frequency_error_is_within_the_window_bound) {
  const double fs = 25600, n = 4096, df = fs / n;
  for (WindowKind k : {WindowKind::hann, WindowKind::blackman}) {
    const double bound = k == WindowKind::hann ? 0.02 : 0.01;
    double worst = 0;
    for (int i = 0; i < 20; ++i) {
      const double d = 0.05 * i + 0.013;
      const double f = (300 + d) * df;
      WelchOptions o;
      o.window = k;
      o.nperseg = 4096;
      o.noverlap = 2048;
      o.scaling = Scaling::spectrum;
      const Spectrum s = welch(test::tones({{1.0, f, 0.5}}, fs, 4096 * 4), 1, fs, o, "V");
      const auto peaks = find_peaks(s.frequency_hz, s.value[0], 1, 0);
      ASSERT_EQ(peaks.size(), 1u);
      const double est_bins = peaks[0].frequency_hz / df - 300;
      EXPECT_NEAR(est_bins, predicted_offset(k, d), 1e-3) << window_name(k) << " d = " << d;
      EXPECT_LE(std::abs(est_bins - d), bound) << window_name(k) << " d = " << d;
      worst = std::max(worst, std::abs(est_bins - d));
    }
    RecordProperty(std::string(window_name(k)) + "_worst_error_bins", std::to_string(worst));
  }
}
