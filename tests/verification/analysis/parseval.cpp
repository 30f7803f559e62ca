// Parseval for the one-sided density: sum_k P_k df = (1/n) sum_j |w_j d_j|^2 / mean(w^2),
// the window-weighted mean square of the detrended segment, averaged over segments.
//  - Rectangular window, nperseg = N, one segment: exactly the mean square (detrend
//    none) or the variance (constant); only round-off, tolerance 1e-12.
//  - Hann, 50 % overlap, Gaussian white noise: the integral estimates the variance
//    sigma^2 with relative standard deviation sqrt(2 S4/S2^2 (1 + 2 rho) / M) for M
//    segments (S4 = sum w^4, rho = sum w_j^2 w_{j+n/2}^2 / S4 the overlap correlation;
//    3/70 for Hann). Tolerance: 5 of those standard deviations against the sample
//    variance of the same data.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "daq/analysis/band_rms.hpp"
#include "daq/analysis/welch.hpp"

using namespace pdrig::daq;

namespace {

double integral(const Spectrum& s, std::size_t axis) {
  double sum = 0;
  for (double v : s.value[axis]) sum += v;
  return sum * s.bin_width_hz();
}

std::vector<float> gaussian(std::size_t n, std::uint64_t seed, double mean, double sigma) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(mean, sigma);
  std::vector<float> x(n);
  for (auto& v : x) v = static_cast<float>(nd(rng));
  return x;
}

}  // namespace

TEST(Parseval, rectangular_single_segment_is_exact) {
  const std::size_t n = 4096;
  const auto x = gaussian(n, 21, 0.5, 2.0);
  long double sq = 0, s = 0;
  for (float v : x) {
    sq += static_cast<long double>(v) * v;
    s += v;
  }
  const double mean_square = static_cast<double>(sq / n);
  const double mean = static_cast<double>(s / n);
  const double variance = mean_square - mean * mean;
  WelchOptions o;
  o.window = WindowKind::rectangular;
  o.nperseg = n;
  o.noverlap = 0;
  o.detrend = Detrend::none;
  const Spectrum p = welch(x, 1, 1000.0, o, "V");
  ASSERT_EQ(p.segments, 1u);
  EXPECT_NEAR(integral(p, 0), mean_square, 1e-12 * mean_square);
  EXPECT_NEAR(band_rms(p, 0, 500).rms[0], std::sqrt(mean_square), 1e-12);
  o.detrend = Detrend::constant;
  EXPECT_NEAR(integral(welch(x, 1, 1000.0, o, "V"), 0), variance, 1e-12 * variance);
  // Spectrum scaling with a rectangular window: sum_k P_k is the mean square itself.
  o.scaling = Scaling::spectrum;
  const Spectrum q = welch(x, 1, 1000.0, o, "V");
  double sum = 0;
  for (double v : q.value[0]) sum += v;
  EXPECT_NEAR(sum, variance, 1e-12 * variance);
}

TEST(Parseval, hann_averaged_white_noise_integrates_to_the_variance) {
  const std::size_t nperseg = 1024, n = 1 << 20;
  const auto x = gaussian(n, 22, -0.3, 1.5);
  WelchOptions o;
  o.nperseg = nperseg;
  o.noverlap = nperseg / 2;
  const Spectrum p = welch(x, 1, 2000.0, o, "V");
  // All samples are covered: (n - 512) / 512 = 2047 segments end at sample n.
  ASSERT_EQ(p.segments, 2047u);
  long double s = 0, sq = 0;
  for (float v : x) s += v;
  const long double mean = s / n;
  for (float v : x) sq += (v - mean) * (v - mean);
  const double variance = static_cast<double>(sq / n);

  const auto w = make_window(WindowKind::hann, nperseg);
  double s2 = 0, s4 = 0, cross = 0;
  for (std::size_t j = 0; j < nperseg; ++j) {
    s2 += w[j] * w[j];
    s4 += std::pow(w[j], 4);
    if (j + nperseg / 2 < nperseg) cross += w[j] * w[j] * std::pow(w[j + nperseg / 2], 2);
  }
  const double rho = cross / s4;
  EXPECT_NEAR(rho, 3.0 / 70.0, 1e-9);  // sin^4 cos^4 over half a period / sin^8
  const double rel_sd = std::sqrt(2 * s4 / (s2 * s2) * (1 + 2 * rho) / p.segments);
  EXPECT_NEAR(integral(p, 0) / variance, 1.0, 5 * rel_sd) << "relative sd " << rel_sd;
}
